// dgraster synth-drive: a synthetic dataset driving the shortest path between two points of a
// map (for tests and demos of batch on a map without recorded drives; poses only, tiny images).
#include <iostream>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "commands.hpp"
#include "common.hpp"
#include "dgkit/core/error.hpp"
#include "dgkit/core/version.hpp"

namespace dgkit::tools::dgraster {

namespace {

struct Args {
  MapArgs map;
  std::string from, to, output, name = "synthetic_0";
  double speed = 8.0, rate = 10.0;
};

void run(const Args& a) {
  const GeoPoint origin = parse_lat_lon_flag("--from", a.from, LatLonAlt::kNone);
  const GeoPoint to = parse_lat_lon_flag("--to", a.to, LatLonAlt::kNone);
  if (!(a.speed > 0.0 && a.speed < 100.0)) throw UsageError("--speed: must be in (0, 100) m/s");
  if (!(a.rate > 0.0 && a.rate <= 1000.0)) throw UsageError("--rate: must be in (0, 1000] Hz");
  const LocalFrame frame(FrameKind::kEnuWgs84, origin);
  const auto g = load_map("dgraster", a.map, frame);
  const Eigen::Vector3d pt = frame.forward(to);
  const auto path = map::shortest_path(g, {0.0, 0.0}, {pt.x(), pt.y()}, 50.0);
  if (path.size() < 2)
    throw DataError(a.map.map, 0, "no drivable path from " + a.from + " to " + a.to + " (within 50 m of a road)");
  const Sequence seq = map::synthetic_drive(path, a.speed, a.rate, frame, a.name);
  DatasetWriter w(a.output);
  const cv::Mat black(2, 4, CV_8UC3, cv::Scalar(0, 0, 0));
  std::vector<std::uint8_t> png;
  cv::imencode(".png", black, png);
  for (const auto& fr : seq.frames) w.put_file(fr.image, png);
  Manifest m;
  m.source_kind = "synthetic";
  m.origin = origin;
  m.image_width = 4;
  m.image_height = 2;
  m.sequences.push_back(seq.info);
  m.provenance_json =
      provenance({{"map", a.map.map}, {"from", a.from}, {"to", a.to}, {"speed", a.speed}, {"rate", a.rate}}).dump();
  w.commit(m, {seq});
  std::cout << "synthetic drive: " << seq.frames.size() << " frames over " << path.size() << " path points -> "
            << a.output << "\n";
}

}  // namespace

void add_synth_drive(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand(
      "synth-drive", "a synthetic dataset driving the shortest path between two map points (tests, demos)");
  auto a = std::make_shared<Args>();
  add_map_options(cmd, a->map);
  cmd->add_option("--from", a->from, "start LAT,LON (also the dataset origin)")->required();
  cmd->add_option("--to", a->to, "destination LAT,LON")->required();
  cmd->add_option("--speed", a->speed, "m/s")->capture_default_str();
  cmd->add_option("--rate", a->rate, "frames per second")->capture_default_str();
  cmd->add_option("--sequence", a->name, "sequence name")->capture_default_str();
  cmd->add_option("-o,--output", a->output, "dataset folder to write")->required();
  cmd->callback([a] { run(*a); });
}

}  // namespace dgkit::tools::dgraster
