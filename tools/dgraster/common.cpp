#include "common.hpp"

#include <cmath>
#include <iostream>

#include "dgkit/core/error.hpp"
#include "dgkit/core/text.hpp"

namespace dgkit::tools::dgraster {

void add_crop_options(CLI::App* cmd, CropArgs& a) {
  auto& c = a.crop;
  add_field(cmd, "--width", c.width, "width", "crop width (px)")->capture_default_str();
  add_field(cmd, "--height", c.height, "height", "crop height (px)")->capture_default_str();
  add_field(cmd, "--resolution", c.resolution, "resolution", "metres per pixel")->capture_default_str();
  cmd->add_option("--ego", a.ego, "ego position in the crop as fractions U,V of width and height (default 0.25,0.5)");
  name_flag("ego_u", "--ego");
  name_flag("ego_v", "--ego");
  add_field(cmd, "--route-width", c.route_width_m, "route_width", "width of the drawn route (m)")
      ->capture_default_str();
  add_field(cmd, "--edge-width", c.edge_width_px, "edge_width", "width of the road-edge lines (px; 0: none)")
      ->capture_default_str();
  add_field(cmd, "--subsamples", c.subsamples, "subsamples", "sub-scanlines per row (anti-aliasing)")
      ->capture_default_str();
}

void add_route_options(CLI::App* cmd, RouteArgs& a, map::RouteSource default_source) {
  a.route.source = default_source;
  add_enum(cmd, "--route", a.route.source, map::kRouteSourceNames,
           "route layer: none, gt-future, graph or snapped (docs/dgraster.md)");
  cmd->add_option("--goal", a.goal, "graph: goal X,Y in the frame (default: the sequence's last frame)");
  add_field(cmd, "--route-horizon", a.route.horizon_s, "horizon_s", "gt-future: seconds of future drawn")
      ->capture_default_str();
  add_field(cmd, "--max-gap", a.route.max_gap_s, "max_gap_s",
            "gt-future: no future across a longer gap between frames (s)")
      ->capture_default_str();
  add_field(cmd, "--match-radius", a.route.match_m, "match_m", "map matching: farthest edge (m)")
      ->capture_default_str();
  add_field(cmd, "--route-length", a.route.max_length_m, "max_length_m",
            "cut the route at this length (m; 0: twice the crop's reach)")
      ->capture_default_str();
}

rasterize::CropOptions resolve(const CropArgs& a) {
  rasterize::CropOptions c = a.crop;
  if (!a.ego.empty()) {
    const auto v = parse_numbers("--ego", a.ego, 2);
    c.ego_u = v[0];
    c.ego_v = v[1];
  }
  throw_if_invalid(c.check());
  return c;
}

map::RouteOptions resolve(const RouteArgs& a) {
  map::RouteOptions r = a.route;
  if (!a.goal.empty()) {
    const auto v = parse_numbers("--goal", a.goal, 2);
    r.goal = map::Vec2{v[0], v[1]};
  }
  throw_if_invalid(r.check());
  return r;
}

Dataset read_dataset_poses(const std::string& dir) {
  ReadOptions ro;
  ro.verify_checksums = false;
  ro.check_images = false;
  return read_dataset(dir, ro);
}

std::unique_ptr<rasterize::Scene> build_scene(const map::RoadGraph& g) { return std::make_unique<rasterize::Scene>(g); }

nlohmann::json crop_json(const rasterize::CropOptions& c) {
  return {{"width", c.width},
          {"height", c.height},
          {"resolution_m_per_px", c.resolution},
          {"ego_u", c.ego_u},
          {"ego_v", c.ego_v},
          {"route_width_m", c.route_width_m},
          {"edge_width_px", c.edge_width_px},
          {"subsamples", c.subsamples},
          {"channels", {"road", "edges", "route"}},
          {"heading", "+u (right)"}};
}

nlohmann::json route_json(const map::RouteOptions& r) {
  nlohmann::json j = {{"source", map::kRouteSourceNames.name(r.source)},
                      {"horizon_s", r.horizon_s},
                      {"step_s", r.step_s},
                      {"max_gap_s", r.max_gap_s},
                      {"match_m", r.match_m},
                      {"max_length_m", r.max_length_m}};
  j["goal"] = r.goal ? nlohmann::json{r.goal->x, r.goal->y} : nlohmann::json("last frame of the sequence");
  return j;
}

}  // namespace dgkit::tools::dgraster
