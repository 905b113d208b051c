#pragma once
// Private to the drive (drive*.cpp): the route on the road graph and the reference path the
// vehicle follows (drive_path.cpp); drive.cpp drives along it.
#include <cstdint>
#include <vector>

#include "dgkit/synth/drive.hpp"
#include "drive_random.hpp"

namespace dgkit::synth::detail {

// Shortest paths (Dijkstra, no U-turn where legs join) chained until the route is long enough.
struct RoutePlan {
  std::vector<std::uint32_t> edges;
  double length = 0.0;
  std::int64_t legs = 0;
};
RoutePlan plan_route(const map::RoadGraph& g, const DriveOptions& o, Rng& rng, double needed_m);

// A junction (3+ roads) the route passes, and a road leaving it other than the route's.
struct RouteJunction {
  std::size_t sample = 0;        // index into RefPath::p nearest the junction's node
  map::Vec2 node{};              // the node (frame m)
  std::uint32_t graph_node = 0;  // its index in the road graph: the same junction on every pass
  bool has_exit = false;         // another road leaves the junction
  map::Vec2 exit_dir{};          // its direction from the node (unit)
  double exit_lane_m = 0.0;      // the lane offset on it (+ = left of travel)
  bool light = false;            // a traffic light controls the route's approach
};

struct RefPath {
  std::vector<map::Vec2> p;        // lane-offset path
  std::vector<double> s;           // arc length along p
  std::vector<double> kappa;       // curvature (1/m)
  std::vector<double> vmax;        // speed profile
  std::vector<std::size_t> stops;  // sample indices where the vehicle stops
  std::vector<double> lane_off;    // the lane's offset from the road's centre line (+ = left)
  std::vector<double> width;       // the road's width (m)
  std::vector<double> vfree;       // speed profile of other traffic: curves and the route's end only
  std::vector<RouteJunction> junctions;
};
// The route's lane centre, rounded, with its curvature, stops and speed profile.
RefPath build_path(const map::RoadGraph& g, const RoutePlan& r, const DriveOptions& o, Rng& rng);

// The speed profile at arc length s (0 past the end).
double profile_at(const RefPath& rp, double s);
// The same of RefPath::vfree.
double free_profile_at(const RefPath& rp, double s);
// Linear interpolation of a per-sample value v at arc length s (clamped to the path).
double sample_at(const RefPath& rp, const std::vector<double>& v, double s);
// Heading of the path at arc length s (rad).
double heading_at(const RefPath& rp, double s);
// Point at arc length s, offset by lat metres to the left of the path.
map::Vec2 point_at(const RefPath& rp, double s, double lat);

}  // namespace dgkit::synth::detail
