#pragma once
// Displacement metrics against the core ground-truth future (docs/dgeval.md has formulas).
#include <cstdint>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "dgkit/core/dataset.hpp"
#include "dgkit/core/enum_table.hpp"
#include "dgkit/core/future.hpp"
#include "dgkit/metrics/bootstrap.hpp"
#include "dgkit/metrics/predictions.hpp"
#include "dgkit/metrics/tags.hpp"

namespace dgkit::metrics {

// kTag: by the frames' tags (EvalOptions::tags, tags.hpp), "untagged" for the others.
enum class GroupBy { kNone, kEnv, kSequence, kTurn, kTag };
inline constexpr auto kGroupBys = make_enum_table<GroupBy>({{GroupBy::kNone, "none"},
                                                            {GroupBy::kEnv, "env"},
                                                            {GroupBy::kSequence, "sequence"},
                                                            {GroupBy::kTurn, "turn"},
                                                            {GroupBy::kTag, "tag"}});
// kGroupBys' names, and "" for none.
bool parse_group_by(const std::string& s, GroupBy& out);
std::string to_string(GroupBy g);

// How invalid ground-truth points (past the sequence end, in a gap) are treated.
enum class Mask {
  kValid,  // mean over valid points only; a sample whose last point is invalid is skipped
  kL5kit,  // invalid points count as zero error and the mean divides by all points (l5kit)
};
inline constexpr auto kMasks = make_enum_table<Mask>({{Mask::kValid, "valid"}, {Mask::kL5kit, "l5kit"}});
bool parse_mask(const std::string& s, Mask& out);
std::string to_string(Mask m);

// minADE_k convention: the ADE of the mode with the smallest final error (Argoverse) or the
// smallest ADE over modes (nuScenes).
enum class MinAde { kArgoverse, kNuscenes };
inline constexpr auto kMinAdes =
    make_enum_table<MinAde>({{MinAde::kArgoverse, "argoverse"}, {MinAde::kNuscenes, "nuscenes"}});
std::string to_string(MinAde m);
// Miss: the best mode's final error (fde) or its largest point error (max, nuScenes) over
// the threshold.
enum class Miss { kFde, kMax };
inline constexpr auto kMisses = make_enum_table<Miss>({{Miss::kFde, "fde"}, {Miss::kMax, "max"}});
std::string to_string(Miss m);

// The classes of dgkit::turn_class (core/future.hpp), in the order --by turn numbers its groups.
enum class TurnClass { kLeft, kRight, kStraight, kUnknown };
inline constexpr auto kTurnClasses = make_enum_table<TurnClass>({{TurnClass::kLeft, "left"},
                                                                 {TurnClass::kRight, "right"},
                                                                 {TurnClass::kStraight, "straight"},
                                                                 {TurnClass::kUnknown, "unknown"}});

// Why a predicted frame is not scored (the keys of Metrics::skipped_by_reason).
enum class SkipReason { kFutureIncomplete, kNoValidFuture };
inline constexpr auto kSkipReasons = make_enum_table<SkipReason>(
    {{SkipReason::kFutureIncomplete, "future_incomplete"}, {SkipReason::kNoValidFuture, "no_valid_future"}});

// The query times scored: dgkit's t_k = horizon k / points, k = 1..points (0.1875 ... 3 s by
// default), or the authors' code's (paper): k = 0..points - 1, their frames 0, 3, ..., 45 at
// 16 Hz (0 ... 2.8125 s), t = 0 included. On the paper grid a frame's point at t = horizon is
// not scored and a frame without a t = 0 point is scored with (0, 0) there (every trajectory
// starts at the ego).
enum class Grid { kDgkit, kPaper };
inline constexpr auto kGrids = make_enum_table<Grid>({{Grid::kDgkit, "dgkit"}, {Grid::kPaper, "paper"}});
std::string to_string(Grid g);
// The query times of future under grid.
std::vector<double> grid_times(const FutureOptions& future, Grid grid);

struct EvalOptions {
  FutureOptions future;         // ground-truth query times and gap tolerance
  Grid grid = Grid::kDgkit;     // which query times of future are scored
  double t_tolerance_s = 1e-3;  // a predicted t must match a query time this closely
  GroupBy by = GroupBy::kNone;
  Mask mask = Mask::kValid;
  MinAde minade = MinAde::kArgoverse;
  Miss miss = Miss::kFde;
  double miss_threshold_m = 2.0;
  double turn_threshold_rad = kTurnThresholdRad;     // |heading change over the horizon| above: left/right
  int bootstrap = 0;                                 // resamples for 95 % intervals (0: none)
  std::uint64_t seed = 1;                            // bootstrap seed
  IntervalMethod interval = IntervalMethod::kBlock;  // bootstrap.hpp: blocks and clusters, or iid frames
  double block_s = 0.0;                              // block length; 0: the horizon or longer (automatic)
  // The frames' tags (by = tag only; joined to each dataset scored, tags.hpp), and whether a
  // group is "ENV/TAG" (compare's columns) instead of "TAG".
  std::shared_ptr<const TagTable> tags;
  bool tags_by_env = false;
  // The block rule of these options (the horizon from future).
  BlockRule block_rule() const { return {interval, block_s, future.horizon_s}; }
  // "" when valid, else "field = value: rule" (the future's own check as core words it).
  std::string check() const;
};

struct Metrics {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  // Single-mode figures of the most probable mode.
  double ade = kNaN;       // mean over samples of the mean L2 error over its points (m)
  double fde = kNaN;       // mean over samples of the L2 error at the last predicted time (m)
  double long_err = kNaN;  // mean |error along the ground-truth heading at each point| (m)
  double lat_err = kNaN;   // mean |error across it| (m)
  double dx_err = kNaN;    // mean |error in ego x| (m)
  double dy_err = kNaN;    // mean |error in ego y| (m)
  // Multi-modal figures over all k modes (equal to ade/fde with one mode).
  double minade = kNaN, minfde = kNaN, miss_rate = kNaN, brier_minfde = kNaN;
  std::int64_t k = 0;  // largest number of modes of a scored sample
  std::int64_t scored = 0;
  std::int64_t skipped = 0;
  std::map<std::string, std::int64_t> skipped_by_reason;
  // Error against horizon: mean L2 error of the most probable mode at each query time, over
  // the samples that predict that time with valid ground truth.
  std::vector<double> horizon_t, horizon_err;
  std::vector<std::int64_t> horizon_n;
  // Bootstrap 95 % intervals (percentile method) when EvalOptions::bootstrap > 0, and the
  // mean block length they resampled (s, weighted by frames; NaN for iid or no intervals).
  Interval ade_ci, fde_ci, minade_ci, minfde_ci;
  double ci_block_s = kNaN;
};

// Per-sample figures, for bootstrap, plots and custom aggregation.
struct SampleResult {
  std::uint32_t sequence = 0;  // index into Dataset::sequences
  std::uint32_t group = 0;     // index into EvalReport::group_keys (0 without grouping)
  std::int64_t index = 0;      // frame
  double ade = 0, fde = 0, lon = 0, lat = 0, dx = 0, dy = 0;
  double minade = 0, minfde = 0, brier = 0;
  bool miss = false;
  std::int64_t modes = 1;
};

struct EvalReport {
  Metrics all;
  Grid grid = Grid::kDgkit;
  IntervalMethod interval = IntervalMethod::kBlock;
  std::vector<double> rate_hz;       // frame rate of each dataset sequence (the blocks' unit)
  std::int64_t points_off_grid = 0;  // grid paper: predicted points at t = horizon, not scored
  GroupBy by = GroupBy::kNone;
  std::map<std::string, Metrics> groups;
  std::vector<std::string> group_keys;  // SampleResult::group -> key
  std::vector<SampleResult> samples;    // scored samples, in dataset order
  std::int64_t frames_without_prediction = 0;
  TagSummary tags;  // by = tag: the tag rows and how many named a frame of the dataset
};

// Scores every predicted frame. Throws OptionError for invalid options, DataError(file, line)
// for a point whose t matches no query time, a frame not in the dataset, or an index out of range.
EvalReport evaluate(const Dataset& ds, const Predictions& preds, const EvalOptions& opts);

// turn_class (the class of a ground-truth future, --by turn) is dgkit::turn_class of
// core/future.hpp: dgtrain balances its batches with the same rule.

// Constant-velocity baseline: the frame's velocity, rotated into the ego frame, times t, at
// every query time of every frame.
Predictions predict_constant_velocity(const Dataset& ds, const FutureOptions& future);

// Constant-acceleration baseline: along the direction of the frame's velocity (the heading when
// at rest), the distance v·t + a·t²/2 with a = core's past_acceleration over accel_window_s
// (past frames only), held at the point where the speed reaches zero.
Predictions predict_constant_acceleration(const Dataset& ds, const FutureOptions& future,
                                          double accel_window_s = kAccelWindowS);

// The built-in baselines.
enum class Baseline { kCv, kCa };
inline constexpr auto kBaselines = make_enum_table<Baseline>({{Baseline::kCv, "cv"}, {Baseline::kCa, "ca"}});
inline constexpr const char* kBaselineNames = "cv (constant velocity) or ca (constant acceleration)";
Predictions predict_baseline(const Dataset& ds, Baseline b, const FutureOptions& future,
                             double accel_window_s = kAccelWindowS);
// By name (kBaselines); OptionError "baseline = NAME: expected ..." for another name.
Predictions predict_baseline(const Dataset& ds, const std::string& name, const FutureOptions& future,
                             double accel_window_s = kAccelWindowS);
bool is_baseline(const std::string& name);

// How the metrics read a dataset: frames.csv only (its checksum is verified), no image checks.
ReadOptions metrics_read_options();

}  // namespace dgkit::metrics
