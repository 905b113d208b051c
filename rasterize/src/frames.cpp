#include "dgkit/rasterize/frames.hpp"

#include <algorithm>
#include <cmath>

namespace dgkit::rasterize {

double crop_reach(const CropOptions& c) {
  const double fx = std::max(c.ego_u, 1.0 - c.ego_u) * c.width;
  const double fy = std::max(c.ego_v, 1.0 - c.ego_v) * c.height;
  return std::hypot(fx, fy) * c.resolution;
}

double route_length(const RouteOptions& route, const CropOptions& crop) {
  return route.max_length_m > 0 ? route.max_length_m : 2.0 * crop_reach(crop);
}

std::optional<MapRegion> map_region(std::span<const Sequence> seqs, const CropOptions& crop, const RouteOptions& route,
                                    double extra_m) {
  if (route.goal) return std::nullopt;
  MapRegion r{1e300, 1e300, -1e300, -1e300};
  double longest = 0.0;
  for (const Sequence& s : seqs) {
    double driven = 0.0;
    for (std::size_t i = 0; i < s.frames.size(); ++i) {
      const auto& p = s.frames[i].p;
      r.min_x = std::min(r.min_x, p.x()), r.max_x = std::max(r.max_x, p.x());
      r.min_y = std::min(r.min_y, p.y()), r.max_y = std::max(r.max_y, p.y());
      if (i > 0) driven += std::hypot(p.x() - s.frames[i - 1].p.x(), p.y() - s.frames[i - 1].p.y());
    }
    longest = std::max(longest, driven);
  }
  if (!(r.min_x <= r.max_x)) return std::nullopt;
  const double m = crop_reach(crop) + route_length(route, crop) + 0.5 * longest + route.match_m + 100.0 + extra_m;
  return MapRegion{r.min_x - m, r.min_y - m, r.max_x + m, r.max_y + m};
}

FrameRouter::FrameRouter(const Dataset& ds, const RoadGraph& g, RouteOptions route, const CropOptions& crop)
    : ds_(ds), g_(g), opts_(std::move(route)) {
  max_len_ = route_length(opts_, crop);
  routers_.resize(ds.sequences.size());
  if (opts_.source != RouteSource::kGraph) return;
  for (std::size_t s = 0; s < ds.sequences.size(); ++s) {
    const auto& fr = ds.sequences[s].frames;
    if (fr.empty()) continue;
    routers_[s] = std::make_unique<Router>(g);
    const Vec2 goal = opts_.goal ? *opts_.goal : Vec2{fr.back().p.x(), fr.back().p.y()};
    const double yaw = opts_.goal ? -100.0 : fr.back().yaw;
    routers_[s]->set_goal(goal, yaw, opts_.match_m);
  }
}

FrameRouter::~FrameRouter() = default;

Pose2 FrameRouter::pose(std::size_t seq, std::size_t frame) const {
  const Frame& f = ds_.sequences.at(seq).frames.at(frame);
  return {f.p.x(), f.p.y(), f.yaw};
}

std::vector<Vec2> FrameRouter::route(std::size_t seq, std::size_t frame, const Pose2& pose) const {
  const Sequence& s = ds_.sequences.at(seq);
  switch (opts_.source) {
    case RouteSource::kNone: return {};
    case RouteSource::kGtFuture: return map::gt_future_route(s, frame, opts_, max_len_);
    case RouteSource::kGraph:
      return routers_[seq] ? routers_[seq]->route_from(pose, opts_.match_m, max_len_) : std::vector<Vec2>{};
    case RouteSource::kSnapped: return snapped_route(g_, s, frame, opts_.match_m, max_len_);
  }
  return {};
}

}  // namespace dgkit::rasterize
