#pragma once
// bench_convert's cases of the JPEG sources, `dgconvert bench2drive` and `dgconvert nuscenes`
// (bench_convert_sources.cpp): each conversion against a bare single-threaded OpenCV loop over the
// same 1600x900 JPEG files (imread -> resize INTER_AREA -> imencode PNG -> write), in the same run.
// Their rates are the counter "frames_per_s" (not items_per_second), so the KITTI/RobotCar ratio
// table leaves them to print_ratios.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <vector>

namespace bench_sources {

// Copies samples/bench2drive's first clip and samples/nuscenes' Boston scene below work, the
// images replaced by photo-like 1600x900 JPEGs (Bench2Drive's and nuScenes' size).
void make(const std::filesystem::path& work);
void register_benchmarks();
// Collects the rates of the runs of these cases (call from the reporter's ReportRuns).
void collect(const std::vector<benchmark::BenchmarkReporter::Run>& runs);
// Prints each case's frames/s and its ratio to its bare loop (call from the reporter's Finalize).
void print_ratios();

}  // namespace bench_sources
