#pragma once
// dgkit::align, trajectory half: read pose files (TUM, KITTI) and dgkit datasets, associate two
// trajectories by time, align the estimate onto the reference (SE(3), Sim(3), yaw-only 4-DoF,
// origin; Umeyama via Eigen) and compute APE and RPE statistics (docs/dgalign.md).
// Depends on dgkit::core and Eigen only.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "dgkit/core/enum_table.hpp"

namespace dgkit::align {

struct Pose {
  std::int64_t t_ns = 0;                                  // time, nanoseconds (any common clock)
  Eigen::Vector3d p = Eigen::Vector3d::Zero();            // position, m
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();  // body-to-world orientation, unit
};

struct Trajectory {
  std::string source;       // file or dataset spec, for messages
  std::vector<Pose> poses;  // strictly increasing t_ns
};

// --- readers: every problem throws DataError naming the file and 1-based line ---------------
enum class PoseFormat { kAuto, kTum, kKitti };
inline constexpr auto kPoseFormatNames = make_enum_table<PoseFormat>(
    {{PoseFormat::kAuto, "auto"}, {PoseFormat::kTum, "tum"}, {PoseFormat::kKitti, "kitti"}});

// TUM: "t x y z qx qy qz qw" per line (t in seconds), blank lines and '#' comments skipped.
// Quaternions with a norm outside 1 +- kQuatNormTolerance are rejected, others normalised.
inline constexpr double kQuatNormTolerance = 1e-2;
Trajectory parse_tum(std::string_view body, const std::string& file);
// KITTI: 12 values per line, the 3x4 row-major [R | t]; R must be a rotation (orthonormal to
// kRotationTolerance, det +1). Timestamps: one line per pose, either seconds ("0.103", "1e-1")
// or a KITTI datetime ("2011-09-26 13:02:25.964389445", UTC).
inline constexpr double kRotationTolerance = 1e-3;
Trajectory parse_kitti(std::string_view poses, const std::string& poses_file, std::string_view times,
                       const std::string& times_file);
// A dgkit dataset "DIR" (exactly one sequence) or "DIR:SEQUENCE"; orientation from roll,
// pitch, yaw (core/pose.hpp).
Trajectory read_dataset_trajectory(const std::string& spec);

struct SourceSpec {
  std::string path;                       // pose file, or dataset DIR[:SEQUENCE]
  PoseFormat format = PoseFormat::kAuto;  // of a file: auto = 8 columns TUM, 12 KITTI
  std::string times;                      // KITTI timestamps file (required for KITTI)
};
// Dataset when path (or its part before the last ':') is a folder, else a pose file.
Trajectory read_trajectory(const SourceSpec& spec);

// Seconds as written ("12.5", "-0.25", "1.3e9") to int64 ns; decimal forms are exact.
bool parse_seconds_ns(std::string_view token, std::int64_t& ns);

// --- association ---------------------------------------------------------------------------
struct AssociationOptions {
  double t_max_diff_s = 0.01;  // a pair's times may differ by at most this (s)
  double t_offset_s = 0.0;     // added to the estimate's times before matching (s)
  std::string check() const;   // empty when valid, else "field = value: rule"
};
// Index pairs, one-to-one and increasing in both trajectories: each estimate pose is matched
// to the nearest reference time within the tolerance (a reference pose claimed twice keeps
// the closer estimate). Trajectories of different length and with gaps are fine.
struct Association {
  std::vector<std::size_t> ref, est;
  std::size_t size() const { return ref.size(); }
};
Association associate(const Trajectory& ref, const Trajectory& est, const AssociationOptions& o);

// --- alignment -----------------------------------------------------------------------------
enum class Dof {
  kSe3,     // rotation + translation (Umeyama)
  kSim3,    // rotation + translation + scale (Umeyama)
  kYaw,     // rotation about z + translation (2-D Umeyama on xy, mean z offset)
  kOrigin,  // the first estimate pose onto the first reference pose
};
inline constexpr auto kDofNames =
    make_enum_table<Dof>({{Dof::kSe3, "se3"}, {Dof::kSim3, "sim3"}, {Dof::kYaw, "yaw"}, {Dof::kOrigin, "origin"}});
// Minimum pairs each needs: se3/sim3 3, yaw 2, origin 1.
std::size_t min_pairs(Dof d);

// x_ref = scale * rotation * x_est + translation.
struct Transform {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  // proper rotation, no scale
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  double scale = 1.0;
  Eigen::Matrix4d matrix() const;   // [scale*rotation | translation; 0 0 0 1]
  Pose apply(const Pose& p) const;  // position mapped, orientation rotated
};
// Least-squares fit on ref[i] ~ T(est[i]) for the first n pairs (n = 0 or > size: all).
// Throws DataError when there are too few pairs or the positions are degenerate for sim3.
Transform fit(std::span<const Pose> ref, std::span<const Pose> est, Dof dof, std::size_t n = 0);

// --- errors --------------------------------------------------------------------------------
struct Stats {
  std::size_t n = 0;
  double rmse = 0, mean = 0, median = 0, std = 0, min = 0, max = 0;  // std: population (1/n)
};
Stats stats_of(std::vector<double> values);  // all zero when empty

struct Errors {
  std::vector<double> trans;    // m, per pair
  std::vector<double> rot_deg;  // degrees, per pair
  Stats trans_stats, rot_stats;
};
// Absolute pose error of already aligned poses (same length).
Errors ape(std::span<const Pose> ref, std::span<const Pose> est);

enum class DeltaUnit { kFrames, kMetres };
inline constexpr auto kDeltaUnitNames = make_enum_table<DeltaUnit>({{DeltaUnit::kFrames, "f"},
                                                                    {DeltaUnit::kMetres, "m"},
                                                                    {DeltaUnit::kFrames, "frames"},
                                                                    {DeltaUnit::kMetres, "metres"},
                                                                    {DeltaUnit::kMetres, "meters"}});
struct RpeOptions {
  double delta = 1.0;  // frames (integer >= 1) or metres (> 0) of path
  DeltaUnit unit = DeltaUnit::kFrames;
  bool all_pairs = false;  // every start pose, not consecutive segments (evo default)
  // Metres: the path measured on the estimate (false, evo's default) or on the reference
  // (evo's --pairs_from_reference).
  bool pairs_from_reference = false;
  double rel_delta_tol = 0.1;  // metres with all_pairs: |path - delta| <= tol * delta (evo's --delta_tol)
  std::string check() const;
};
// The pose pairs (i, j) of evo_rpe (evo/core/filters.py), on the associated sequences:
// - frames: i = 0, d, 2d, ... and j = i + d; with all_pairs every i.
// - metres, consecutive: the poses where the path accumulated since the previous such pose
//   (from pose 0 for the first) reaches delta; pairs of consecutive ones. The first pair thus
//   starts delta metres in, not at pose 0.
// - metres, all_pairs: for every i, the j > i whose path from i is nearest delta, kept when
//   within rel_delta_tol * delta.
std::vector<std::pair<std::size_t, std::size_t>> rpe_pairs(std::span<const Pose> ref, std::span<const Pose> est,
                                                           const RpeOptions& o);
// Relative pose error (ref_i^-1 ref_j)^-1 (est_i^-1 est_j) over rpe_pairs.
Errors rpe(std::span<const Pose> ref, std::span<const Pose> est, const RpeOptions& o);

// --- the whole `dgalign traj` computation, callable from tests -----------------------------
struct TrajOptions {
  AssociationOptions assoc;
  Dof dof = Dof::kSe3;
  std::int64_t n_align = 0;  // first N pairs only; 0 = all
  RpeOptions rpe;
  std::string check() const;
};
struct TrajReport {
  std::size_t ref_poses = 0, est_poses = 0, pairs = 0, aligned_on = 0;
  double max_abs_dt_s = 0.0;  // largest |t_ref - (t_est + offset)| among the pairs
  Association association;    // the pairs; ape.trans[k] is pair k's error
  Transform transform;
  Errors ape, rpe;
};
TrajReport evaluate(const Trajectory& ref, const Trajectory& est, const TrajOptions& o);

}  // namespace dgkit::align
