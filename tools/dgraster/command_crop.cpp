// dgraster crop: one crop at a pose given by lat/lon, by x/y in a dataset's frame (or, for an
// OpenDRIVE map, in the file's own frame), or by a dataset frame (--sequence/--index, which also
// enables the gt-future and snapped routes).
#include <cmath>
#include <iostream>
#include <limits>
#include <utility>

#include "commands.hpp"
#include "common.hpp"
#include "dgkit/core/error.hpp"
#include "dgkit/core/fs.hpp"
#include "dgkit/core/text.hpp"
#include "dgkit/rasterize/frames.hpp"

namespace dgkit::tools::dgraster {

namespace {

constexpr double kUnset = std::numeric_limits<double>::quiet_NaN();

struct Args {
  MapArgs map;
  CropArgs crop;
  RouteArgs route;
  double lat = kUnset, lon = kUnset, x = kUnset, y = kUnset, yaw = kUnset;
  std::string dataset, origin, sequence, output;
  std::int64_t index = -1;
};

// Exactly one way of giving the pose, with what it needs; true when --x/--y are an OpenDRIVE
// map's own coordinates.
bool check_pose_args(const Args& a) {
  for (const auto& [flag, v] :
       {std::pair{"--lat", a.lat}, {"--lon", a.lon}, {"--x", a.x}, {"--y", a.y}, {"--yaw", a.yaw}})
    if (!std::isnan(v) && !std::isfinite(v))  // NaN is "not given"
      throw UsageError(std::string(flag) + " = " + text::format_double(v) + ": expected a finite number");
  const bool has_ll = !std::isnan(a.lat) || !std::isnan(a.lon);
  const bool has_xy = !std::isnan(a.x) || !std::isnan(a.y);
  const bool has_frame = !a.sequence.empty() || a.index >= 0;
  if (static_cast<int>(has_ll) + static_cast<int>(has_xy) + static_cast<int>(has_frame) != 1)
    throw UsageError("give the pose as exactly one of --lat/--lon, --x/--y or --sequence/--index");
  if (has_ll && (std::isnan(a.lat) || std::isnan(a.lon))) throw UsageError("--lat and --lon go together");
  if (has_xy && (std::isnan(a.x) || std::isnan(a.y))) throw UsageError("--x and --y go together");
  if (has_frame && (a.sequence.empty() || a.index < 0)) throw UsageError("--sequence and --index go together");
  if (!has_frame && std::isnan(a.yaw)) throw UsageError("--yaw RAD is required (ENU: 0 = east, counter-clockwise)");
  // An OpenDRIVE map has its own frame: --x/--y alone are the file's inertial x/y (m).
  const bool file_frame = has_xy && a.dataset.empty() && a.origin.empty() && map::is_opendrive_file(a.map.map);
  if ((has_xy || has_frame) && a.dataset.empty() && a.origin.empty() && !file_frame)
    throw UsageError(has_frame ? "--sequence/--index need --dataset DIR"
                               : "--x/--y need --dataset DIR or --origin LAT,LON[,ALT] (or an OpenDRIVE --map, "
                                 "whose own x/y they then are)");
  if (!a.dataset.empty() && !a.origin.empty()) throw UsageError("--dataset and --origin exclude each other");
  return file_frame;
}

// Where the crop is: the frame, the ego pose in it and, for --sequence/--index, the dataset frame.
struct Placement {
  std::optional<Dataset> ds;
  const Sequence* seq = nullptr;
  std::size_t index = 0;
  LocalFrame frame{FrameKind::kEnuWgs84, GeoPoint{}};
  map::Pose2 pose;
};

LocalFrame frame_of(const Args& a, const std::optional<Dataset>& ds) {
  if (ds) return {ds->manifest.frame, ds->manifest.origin};
  if (!a.origin.empty()) return {FrameKind::kEnuWgs84, parse_lat_lon_flag("--origin", a.origin)};
  return {FrameKind::kEnuWgs84, {a.lat, a.lon, 0.0}};
}

Placement place(const Args& a) {
  Placement at;
  if (!a.dataset.empty()) {
    ReadOptions ro;
    ro.verify_checksums = false;
    ro.check_images = false;
    at.ds = read_dataset(a.dataset, ro);
  }
  at.frame = frame_of(a, at.ds);
  if (!a.sequence.empty()) {
    at.seq = at.ds->find(a.sequence);
    if (at.seq == nullptr) throw UsageError("--sequence: '" + a.sequence + "' is not in " + a.dataset);
    if (a.index >= static_cast<std::int64_t>(at.seq->frames.size()))
      throw UsageError("--index: " + std::to_string(a.index) + " is past the sequence's " +
                       std::to_string(at.seq->frames.size()) + " frames");
    at.index = static_cast<std::size_t>(a.index);
    const Frame& f = at.seq->frames[at.index];
    at.pose = {f.p.x(), f.p.y(), std::isnan(a.yaw) ? f.yaw : a.yaw};
  } else if (!std::isnan(a.x)) {
    at.pose = {a.x, a.y, a.yaw};
  } else {
    const Eigen::Vector3d p = at.frame.forward({a.lat, a.lon, at.frame.origin().alt});
    at.pose = {p.x(), p.y(), a.yaw};
  }
  return at;
}

void check_route_source(const map::RouteOptions& o, const Placement& at) {
  if ((o.source == map::RouteSource::kGtFuture || o.source == map::RouteSource::kSnapped) && at.seq == nullptr)
    throw UsageError("--route " + std::string(map::kRouteSourceNames.name(o.source)) +
                     " needs a dataset frame: --dataset DIR --sequence S --index I");
  if (o.source == map::RouteSource::kGraph && !o.goal && at.seq == nullptr)
    throw UsageError("--route graph needs --goal X,Y (or a dataset frame, whose sequence end is the goal)");
}

std::vector<map::Vec2> route_of(const map::RoadGraph& g, const map::RouteOptions& o, const Placement& at,
                                double max_len) {
  switch (o.source) {
    case map::RouteSource::kNone: return {};
    case map::RouteSource::kGtFuture: return map::gt_future_route(*at.seq, at.index, o, max_len);
    case map::RouteSource::kSnapped: return map::snapped_route(g, *at.seq, at.index, o.match_m, max_len);
    case map::RouteSource::kGraph: {
      map::Router router(g);
      const auto& last = at.seq ? at.seq->frames.back() : Frame{};
      const map::Vec2 goal = o.goal ? *o.goal : map::Vec2{last.p.x(), last.p.y()};
      if (router.set_goal(goal, o.goal ? -100.0 : last.yaw, o.match_m))
        return router.route_from(at.pose, o.match_m, max_len);
      return {};
    }
  }
  return {};
}

// The part of the map this crop can reach: its sequence's (the graph route's goal is the
// sequence's last frame), or the crop's own pose's.
std::optional<map::MapRegion> region_of(const Placement& at, const rasterize::CropOptions& crop,
                                        const map::RouteOptions& route) {
  if (at.seq) return rasterize::map_region({at.seq, 1}, crop, route);
  Sequence one;
  one.frames.emplace_back().p = {at.pose.x, at.pose.y, 0.0};
  return rasterize::map_region({&one, 1}, crop, route);
}

void run(const Args& a) {
  const auto crop = resolve(a.crop);
  const auto route_opts = resolve(a.route);
  MapArgs map_args = a.map;
  map_args.file_frame = check_pose_args(a);
  const Placement at = place(a);
  check_route_source(route_opts, at);
  const auto g = load_map("dgraster", map_args, at.frame, region_of(at, crop, route_opts));
  const auto scene = build_scene(g);
  rasterize::Rasterizer r(*scene, crop);
  const auto route = route_of(g, route_opts, at, rasterize::route_length(route_opts, crop));
  rasterize::CropImage img;
  rasterize::set_denormal_flags_for_this_thread();
  r.render(at.pose, route, img);
  write_file_atomic(a.output, encode_png(img));
  const bool no_route = route_opts.source != map::RouteSource::kNone && route.size() < 2;
  std::cout << a.output << ": " << img.width << "x" << img.height << " px, " << crop.resolution << " m/px, pose x "
            << at.pose.x << " y " << at.pose.y << " yaw " << at.pose.yaw << ", route "
            << map::kRouteSourceNames.name(route_opts.source) << (no_route ? " (no route found)" : "") << "\n";
}

}  // namespace

void add_crop(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand("crop", "one crop at a pose, written as PNG");
  auto a = std::make_shared<Args>();
  add_map_options(cmd, a->map);
  cmd->add_option("--lat", a->lat, "ego latitude (deg, WGS84)");
  cmd->add_option("--lon", a->lon, "ego longitude (deg, WGS84)");
  cmd->add_option("--yaw", a->yaw, "heading (rad, ENU: 0 = east, counter-clockwise)");
  cmd->add_option("--x", a->x, "ego x in the frame (m, east; an OpenDRIVE map alone: the file's x)");
  cmd->add_option("--y", a->y, "ego y in the frame (m, north; an OpenDRIVE map alone: the file's y)");
  cmd->add_option("--dataset", a->dataset, "dgkit dataset whose frame --x/--y (or --sequence/--index) refer to");
  cmd->add_option("--origin", a->origin, "frame origin LAT,LON[,ALT] for --x/--y without a dataset");
  cmd->add_option("--sequence", a->sequence, "pose of this dataset sequence's frame --index");
  cmd->add_option("--index", a->index, "frame index in --sequence");
  cmd->add_option("-o,--output", a->output, "PNG to write")->required();
  add_crop_options(cmd, a->crop);
  add_route_options(cmd, a->route, map::RouteSource::kNone);
  cmd->callback([a] { run(*a); });
}

}  // namespace dgkit::tools::dgraster
