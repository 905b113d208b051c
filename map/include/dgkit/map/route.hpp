#pragma once
// Route sources: the polyline drawn in a crop's route layer (docs/dgraster.md#routes).
//   gt-future  the frame's ground-truth future path (core's future_of). What the paper draws;
//              it leaks the answer the model is asked to predict: use it only to reproduce.
//   graph      shortest path on the road graph from the map-matched current pose to a goal
//              (the sequence's last frame, or a given point); no future information except
//              the destination, as a navigation system would have.
//   snapped    the ground-truth path snapped onto graph edges, extended along the straightest
//              continuation to the crop edge (leaks the future too, but only at graph level).
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "dgkit/core/dataset.hpp"
#include "dgkit/core/enum_table.hpp"
#include "dgkit/map/graph.hpp"

namespace dgkit::map {

enum class RouteSource { kNone, kGtFuture, kGraph, kSnapped };
inline constexpr auto kRouteSourceNames = make_enum_table<RouteSource>({{RouteSource::kNone, "none"},
                                                                        {RouteSource::kGtFuture, "gt-future"},
                                                                        {RouteSource::kGraph, "graph"},
                                                                        {RouteSource::kSnapped, "snapped"}});

struct RouteOptions {
  RouteSource source = RouteSource::kGraph;
  double horizon_s = 30.0;    // gt-future: future sampled up to this time ...
  double step_s = 0.1;        // ... at this step (s)
  double max_gap_s = 0.3;     // gt-future: core's gap rule
  double match_m = 20.0;      // map matching: farthest edge considered (m)
  double max_length_m = 0;    // route cut at this length along it; 0 = twice the crop's reach
  std::optional<Vec2> goal;   // graph: goal in the frame; default the sequence's last frame
  std::string check() const;  // "" when valid, else "field = value: rule"
};

// Truncates a polyline at the given length along it.
std::vector<Vec2> cut_polyline(std::vector<Vec2> line, double max_length);

// gt-future: frame positions from frame i on, in frame coordinates.
std::vector<Vec2> gt_future_route(const Sequence& seq, std::size_t i, const RouteOptions& opts, double max_length);

// Shortest-path routing towards one goal (Dijkstra on the reversed graph, once per goal).
class Router {
 public:
  explicit Router(const RoadGraph& g) : g_(g) {}
  // False when the goal matches no edge within match_m.
  bool set_goal(Vec2 goal, double goal_yaw, double match_m);
  // graph: route from the map-matched pose; empty if unmatched or the goal is unreachable.
  std::vector<Vec2> route_from(const Pose2& p, double match_m, double max_length) const;

 private:
  const RoadGraph& g_;
  Match goal_{};
  bool has_goal_ = false;
  std::vector<double> dist_;         // m to the goal from each node
  std::vector<std::uint32_t> next_;  // edge to take from each node (or UINT32_MAX)
};

// snapped: ground-truth frames i.. snapped to edges, then extended along the graph.
std::vector<Vec2> snapped_route(const RoadGraph& g, const Sequence& seq, std::size_t i, double match_m,
                                double max_length);

// Polyline of the shortest drivable path between two points (for synthetic drives); empty
// when there is none.
std::vector<Vec2> shortest_path(const RoadGraph& g, Vec2 from, Vec2 to, double match_m);

// A synthetic sequence driving a polyline at constant speed, sampled at rate_hz, with poses
// in frame (and lat/lon through frame). Images are named images/<name>/<index:06d>.png.
Sequence synthetic_drive(const std::vector<Vec2>& path, double speed, double rate_hz, const LocalFrame& frame,
                         const std::string& name);

}  // namespace dgkit::map
