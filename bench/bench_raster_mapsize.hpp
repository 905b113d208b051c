#pragma once
// Figure 5 of bench_raster: setup, memory and ms per crop against the size of the map
// (bench_raster_mapsize.cpp).

namespace dgkit::bench {

// The series: Oxford as PBF, 5x2 and 10x10 tiled copies of it (written to a temporary folder,
// or keep_dir when given), each measured in a fresh process (self --map-size-case ...) for the
// whole-map union and the lazy tiles. Prints the table; returns 0 on success.
int map_size_series(const char* self, int crops, int repeat, bool old_at_largest, const char* keep_dir);

// One measurement, in its own process so that RSS is its own: prints one JSON line.
int map_size_case(int argc, char** argv);

}  // namespace dgkit::bench
