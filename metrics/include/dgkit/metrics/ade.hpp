#pragma once
// Single-mode displacement metrics against the core ground-truth future (docs/metrics.md).
#include <cstdint>
#include <limits>
#include <map>
#include <string>

#include "dgkit/core/dataset.hpp"
#include "dgkit/core/future.hpp"
#include "dgkit/metrics/predictions.hpp"

namespace dgkit::metrics {

enum class GroupBy { kNone, kEnv, kSequence };
bool parse_group_by(const std::string& s, GroupBy& out);
std::string to_string(GroupBy g);

struct EvalOptions {
  FutureOptions future;             // ground-truth query times and gap tolerance
  double t_tolerance_s = 1e-3;      // a predicted t must match a query time this closely
  GroupBy by = GroupBy::kNone;
  std::string check() const;
};

struct Metrics {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  double ade = kNaN;       // mean over samples of the mean L2 error over valid points (m)
  double fde = kNaN;       // mean over samples of the L2 error at the last predicted time (m)
  double long_err = kNaN;  // mean |error along the ground-truth heading at each point| (m)
  double lat_err = kNaN;   // mean |error across it| (m)
  std::int64_t scored = 0;
  std::int64_t skipped = 0;
  std::map<std::string, std::int64_t> skipped_by_reason;
};

struct EvalReport {
  Metrics all;
  GroupBy by = GroupBy::kNone;
  std::map<std::string, Metrics> groups;
  std::int64_t frames_without_prediction = 0;
  std::int64_t points_per_sample_max = 0;
};

// Scores the most probable mode of each predicted frame. Throws DataError(file, line) for a
// point whose t matches no query time, a frame not in the dataset, or an index out of range.
EvalReport evaluate(const Dataset& ds, const Predictions& preds, const EvalOptions& opts);

// Constant-velocity baseline: the frame's velocity, rotated into the ego frame, times t, at
// every query time of every frame.
Predictions predict_constant_velocity(const Dataset& ds, const FutureOptions& future);

}  // namespace dgkit::metrics
