#pragma once
// dgkit::align_map — the map half of dgalign (docs/dgalign.md#dgalign-map): ICP (PCL) of a
// dataset's trajectories onto points sampled densely along the OSM roads of a
// map::RoadGraph (centre lines, or lane centres by driving side), per sequence or per
// window of path length with blending, with refusal rules; the result becomes a pose set of the
// dataset (core/dataset.hpp).
//
// Layering: this library sits above dgkit::align and dgkit::map (the road graph has one
// reader, map::read_osm). PCL is a private dependency of src/map_icp.cpp only: neither
// this header nor dgkit::align (traj) nor dgkit::map sees PCL.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <nlohmann/json_fwd.hpp>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "dgkit/align/traj.hpp"
#include "dgkit/core/dataset.hpp"

namespace dgkit::map {
class RoadGraph;
}

namespace dgkit::align {

enum class MapMode {
  k2d,  // x, y, rotation about z (PCL TransformationEstimation2D); z and tilt unchanged
  k3d,  // 6 DoF (TransformationEstimationSVD) onto the map plane z = 0 (OSM has no heights):
        // also levels the track and moves it to z = 0 — only for flat areas
};
inline constexpr auto kMapModeNames = make_enum_table<MapMode>({{MapMode::k2d, "2d"}, {MapMode::k3d, "3d"}});

// Which lines of the map the poses are pulled onto.
enum class LaneMode {
  kCentre,  // way centre lines, direction ignored
  kRight,   // right-hand traffic: two-way ways give two lines offset by width/4 to the right of
            // each direction of travel, one-way ways their centre line in their direction;
            // matching then also compares headings (heading_weight)
  kLeft,    // the same for left-hand traffic (UK: Oxford)
};
inline constexpr auto kLaneModeNames = make_enum_table<LaneMode>({{LaneMode::kCentre, "centre"},
                                                                  {LaneMode::kRight, "right"},
                                                                  {LaneMode::kLeft, "left"},
                                                                  {LaneMode::kCentre, "center"}});

struct MapAlignOptions {
  MapMode mode = MapMode::k2d;
  LaneMode lanes = LaneMode::kCentre;
  // Correspondences farther than this are dropped (robust to off-map stretches). ICP runs twice:
  // at max_corr_m, then at max_corr_m / 4 (at least 2 * sample_m) from the first result.
  double max_corr_m = 10.0;
  double window_m = 0.0;        // 0: one transform per sequence; else windows of this path length
  double sample_m = 0.5;        // spacing of the points sampled along the map lines (m)
  double track_step_m = 1.0;    // ICP uses one pose per this much path (standing still weighs nothing)
  double heading_weight = 5.0;  // lanes right/left: metres of distance one radian of heading costs
  int max_iterations = 60;      // per ICP pass
  // Refusal rules (the whole run is refused, nothing is written):
  double min_inliers = 0.5;   // fraction of poses within max_corr_m of a map line after the fit
  double max_shift_m = 30.0;  // largest displacement of any pose by the correction
  double max_rot_deg = 10.0;  // largest rotation angle of a transform
  // A sequence whose mean distance changes by less than this keeps its poses (already
  // aligned); if that holds for every sequence nothing is written (exit 0). Growth by more than
  // this is a refusal (worse).
  double min_gain_m = 0.01;
  std::string check() const;  // empty when valid, else "field = value: rule"
};

// Distance of poses to the nearest map line (exact point-to-segment distance), xy only.
struct DistanceStats {
  std::size_t n = 0;
  double mean = 0, median = 0, p95 = 0, max = 0;
  double inliers = 0;  // fraction within max_corr_m
};

// The map lines as a point cloud with a kd-tree (PCL inside), cropped to a box.
class MapTarget {
 public:
  // Samples the graph's lines (lanes mode of opts) inside [min, max] (frame xy, m); lines that
  // leave the box are cut. DataError when no road lies in the box.
  MapTarget(const map::RoadGraph& g, const MapAlignOptions& opts, Eigen::Vector2d min, Eigen::Vector2d max);
  ~MapTarget();
  MapTarget(const MapTarget&) = delete;
  MapTarget& operator=(const MapTarget&) = delete;

  std::size_t points() const;    // sampled map points
  std::size_t segments() const;  // line segments they were sampled from
  // Exact distance from p to the nearest map line segment (xy), within the box's roads.
  double distance(const Eigen::Vector2d& p) const;
  DistanceStats stats(std::span<const Eigen::Vector3d> positions) const;

  struct Impl;
  const Impl& impl() const { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
  MapAlignOptions opts_;
};

// The box (frame xy) a dataset's map target needs: every pose, plus a margin covering the
// largest allowed shift and correspondence distance.
void map_box(std::span<const Eigen::Vector3d> positions, const MapAlignOptions& opts, Eigen::Vector2d& min,
             Eigen::Vector2d& max);

// One window of a windowed fit (or the whole sequence): poses [first, last], path length
// [s_from, s_to] (m), its transform (x_map = R x + t) and how its ICP went.
struct WindowFit {
  std::size_t first = 0, last = 0;
  double s_from = 0, s_to = 0;
  Transform transform;
  bool converged = false;
  int iterations = 0;
  double fitness = 0;     // PCL fitness score: mean squared correspondence distance (m^2)
  bool fallback = false;  // window fit failed or did worse: the sequence transform is used
  std::string note;       // why it fell back
};

// How fitting one track went. refusal is empty when the result may be written.
struct TrackFit {
  WindowFit sequence;              // the fit over the whole track
  std::vector<WindowFit> windows;  // window_m > 0 only
  DistanceStats before, after;
  double max_shift_m = 0;       // largest displacement of a pose
  double rot_deg = 0;           // largest rotation angle among the transforms used
  std::string refusal;          // "not converged: ...", "worse: ...", "beyond limits: ..."
  bool gain_below_min = false;  // improvement of the mean < min_gain_m: the poses stay as they were
  // Per pose: corrected position and the rotation applied to its orientation.
  std::vector<Eigen::Vector3d> positions;
  std::vector<Eigen::Quaterniond> rotations;
};

// ICP of one track (positions in the frame, with per-pose headings for lanes right/left; yaw
// may be empty in centre mode) onto the map. Never throws for a bad fit: it fills refusal.
TrackFit fit_track(const MapTarget& map, std::span<const Eigen::Vector3d> positions, std::span<const double> yaw,
                   const MapAlignOptions& opts);

// The whole `dgalign map` computation on a dataset, callable from tests.
struct MapAlignReport {
  std::size_t map_points = 0, map_segments = 0;
  std::vector<std::string> names;  // sequences, manifest order
  std::vector<TrackFit> fits;      // same order
  // "aligned" (write the pose set), "already aligned" (nothing to write) or "refused".
  std::string status;
  std::string message;              // for refused: which sequence and why
  std::vector<Sequence> corrected;  // the dataset's sequences with the corrected poses
};
MapAlignReport align_to_map(const Dataset& ds, const map::RoadGraph& g, const MapAlignOptions& opts);

// JSON of the effective options and of a report (what `dgalign map --format json` prints).
nlohmann::json options_json(const MapAlignOptions& opts);
nlohmann::json report_json(const MapAlignReport& r);

// The creator's record of a pose set made from a report (options, per sequence transform,
// windows and statistics), as stored in the manifest's pose_sets[].details.
std::string map_details_json(const MapAlignReport& r, const MapAlignOptions& opts, const std::string& map_file,
                             const std::string& map_sha256);

}  // namespace dgkit::align
