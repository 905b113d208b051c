#pragma once
// The crop of a dataset frame as dgraster batch draws it: the frame's pose and its route
// (docs/dgraster.md#routes). One definition for the PNG sets of dgraster batch and the crops
// that dgkit::sample renders at load time, so both give the same pixels.
#include <cstddef>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "dgkit/core/dataset.hpp"
#include "dgkit/map/graph.hpp"
#include "dgkit/rasterize/raster.hpp"
#include "dgkit/map/route.hpp"

namespace dgkit::rasterize {

// The road map's types, as the drawing uses them (dgkit/map).
using map::MapOptions;
using map::MapRegion;
using map::Pose2;
using map::RoadGraph;
using map::RouteOptions;
using map::Router;
using map::RouteSource;
using map::Vec2;

// Distance (m) from the ego to the farthest corner of the crop window.
double crop_reach(const CropOptions& c);

// The length a route is cut at: RouteOptions::max_length_m, or twice the crop's reach.
double route_length(const RouteOptions& route, const CropOptions& crop);

// The box of the frame that the crops and routes of these sequences can reach, for
// MapOptions::region: the bounding box of their poses grown by the crop's reach, the route's
// length and half the longest sequence's driven length (a shortest path between two poses of a
// drive is no longer than the drive between them, so none of its points is farther than half
// of that from one of them), plus the match distance, 100 m and extra_m (how far a crop may be
// moved off its pose: live crops' jitter). Unset (the whole map) when the route has an explicit
// goal, which a shortest path may reach by any detour, or there are no poses.
std::optional<MapRegion> map_region(std::span<const Sequence> seqs, const CropOptions& crop, const RouteOptions& route,
                                    double extra_m = 0.0);

// Routes of the frames of one dataset. The dataset and the graph must outlive it. Thread-safe
// after construction (route() only reads).
class FrameRouter {
 public:
  // Sets up one Router per sequence for the graph source (goal: the given point, else the
  // sequence's last frame).
  FrameRouter(const Dataset& ds, const RoadGraph& g, RouteOptions route, const CropOptions& crop);
  ~FrameRouter();
  FrameRouter(const FrameRouter&) = delete;
  FrameRouter& operator=(const FrameRouter&) = delete;

  const RouteOptions& options() const { return opts_; }
  // The frame's pose in the dataset frame (x, y, yaw).
  Pose2 pose(std::size_t seq, std::size_t frame) const;
  // The route drawn in frame f of sequence s (seen from pose); empty when the source finds none
  // or is "none".
  std::vector<Vec2> route(std::size_t seq, std::size_t frame, const Pose2& pose) const;

 private:
  const Dataset& ds_;
  const RoadGraph& g_;
  RouteOptions opts_;
  double max_len_ = 0.0;
  std::vector<std::unique_ptr<Router>> routers_;
};

}  // namespace dgkit::rasterize
