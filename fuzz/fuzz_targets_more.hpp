#pragma once
// Entry points of the parsers above core/convert/metrics: OSM maps (rasterize) and pose files
// (align); dgtrain config files are in fuzz_targets_train.hpp. Same contract as
// fuzz_targets.hpp: only DataError and UsageError may escape a parser.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "dgkit/align/traj.hpp"
#include "dgkit/core/geodesy.hpp"
#include "dgkit/map/graph.hpp"
#include "dgkit/metrics/tags.hpp"
#include "fuzz_targets.hpp"

namespace dgkit::fuzz {

// An OSM file (the reader picked by its name) read as dgraster reads a map: lenient, then strict.
inline void read_map_both_ways(const fs::path& f) {
  static const LocalFrame frame(FrameKind::kEnuWgs84, {51.7600, -1.2620, 0.0});
  expect_only_data_errors([&] {
    const map::RoadGraph g = map::read_osm(f, frame);
    (void)map::describe(g.stats);
    (void)g.match({0, 0}, -20, 1e4);
  });
  map::MapOptions strict;
  strict.strict = true;
  expect_only_data_errors([&] { (void)map::read_osm(f, frame, strict); });
}

// (8) An OSM XML file, then matched.
inline void osm(const std::uint8_t* d, std::size_t n) {
  const fs::path f = scratch() / "map.osm";
  put(f, d, n);
  read_map_both_ways(f);
}

// (8b) An OSM PBF file: dgkit::map's own PBF decoder (map/src/osm_pbf*.cpp).
inline void osm_pbf(const std::uint8_t* d, std::size_t n) {
  const fs::path f = scratch() / "map.osm.pbf";
  put(f, d, n);
  read_map_both_ways(f);
}

// (9a) A TUM pose file.
inline void traj_tum(const std::uint8_t* d, std::size_t n) {
  const std::string_view body(reinterpret_cast<const char*>(d), n);
  expect_only_data_errors([&] { (void)align::parse_tum(body, "fuzz.tum"); });
}

// (9b) A KITTI pose file and its timestamps: the bytes before the first NUL are the poses, the
// rest the timestamps; without a NUL the timestamps are 0.1 s apart, one per pose line.
inline void traj_kitti(const std::uint8_t* d, std::size_t n) {
  const std::string_view all(reinterpret_cast<const char*>(d), n);
  const auto nul = all.find('\0');
  const std::string_view poses = all.substr(0, nul);
  std::string times;
  if (nul != std::string_view::npos) {
    times = std::string(all.substr(nul + 1));
  } else {
    const auto lines = std::count(poses.begin(), poses.end(), '\n') + 1;
    for (std::ptrdiff_t i = 0; i < lines && i < 100000; ++i) times += std::to_string(i) + ".1\n";
  }
  expect_only_data_errors([&] { (void)align::parse_kitti(poses, "fuzz.kitti", times, "fuzz.times"); });
}

// (10) A frame tags file (dgeval --tags): parsed, then joined to a small dataset of two
// sequences (the join's index, time and duplicate paths).
inline void frame_tags(const std::uint8_t* d, std::size_t n) {
  static const Dataset ds = [] {
    Dataset out;
    for (const char* name : {"a", "b"}) {
      Sequence s;
      s.info.name = name;
      s.info.env = "e";
      for (int i = 0; i < 4; ++i) {
        Frame f;
        f.index = i;
        f.t_ns = 1000 * i;
        s.frames.push_back(f);
      }
      s.info.frames = 4;
      out.sequences.push_back(s);
    }
    return out;
  }();
  const std::string body(reinterpret_cast<const char*>(d), n);
  expect_only_data_errors([&] {
    metrics::TagTable t;
    metrics::parse_tags(body, "fuzz.csv", t);
    const metrics::FrameTags tags = metrics::join_tags(t, ds, true);
    (void)metrics::unmatched_tags_warning(metrics::summarize_tags(t, {&ds}));
    (void)tags.names.size();
  });
}

}  // namespace dgkit::fuzz
