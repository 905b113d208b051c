// The built-in predictors of dgeval --baseline (ade.hpp).
#include <algorithm>
#include <cmath>
#include <limits>

#include "dgkit/core/error.hpp"
#include "dgkit/core/text.hpp"
#include "dgkit/metrics/ade.hpp"

namespace dgkit::metrics {

Predictions predict_constant_velocity(const Dataset& ds, const FutureOptions& future) {
  const std::vector<double> qt = query_times(future);
  Predictions p;
  p.file = "<constant-velocity baseline>";
  for (const auto& seq : ds.sequences) {
    for (const auto& f : seq.frames) {
      const double c = std::cos(f.yaw), s = std::sin(f.yaw);
      const double vx = c * f.v.x() + s * f.v.y();
      const double vy = -s * f.v.x() + c * f.v.y();
      PredictionSample smp{seq.info.name, f.index, 0, 1.0, {}};
      for (double t : qt) smp.points.push_back({t, vx * t, vy * t, 0});
      p.samples.push_back(std::move(smp));
    }
  }
  return p;
}

Predictions predict_constant_acceleration(const Dataset& ds, const FutureOptions& future, double accel_window_s) {
  if (std::string e = accel_window_rule(accel_window_s); !e.empty())
    throw OptionError("accel_window_s", text::format_double(accel_window_s), e);
  const std::vector<double> qt = query_times(future);
  Predictions p;
  p.file = "<constant-acceleration baseline>";
  for (const auto& seq : ds.sequences) {
    for (std::size_t i = 0; i < seq.frames.size(); ++i) {
      const Frame& f = seq.frames[i];
      const double c = std::cos(f.yaw), s = std::sin(f.yaw);
      const double vx = c * f.v.x() + s * f.v.y(), vy = -s * f.v.x() + c * f.v.y();
      const double v = std::hypot(vx, vy);
      const double ux = v > 1e-6 ? vx / v : 1.0, uy = v > 1e-6 ? vy / v : 0.0;
      const double a = past_acceleration(seq, i, accel_window_s, future.max_gap_s);
      const double t_stop = a < 0 ? v / -a : std::numeric_limits<double>::infinity();
      PredictionSample smp{seq.info.name, f.index, 0, 1.0, {}};
      for (double t : qt) {
        const double tt = std::min(t, t_stop);
        const double d = v * tt + 0.5 * a * tt * tt;
        smp.points.push_back({t, ux * d, uy * d, 0});
      }
      p.samples.push_back(std::move(smp));
    }
  }
  return p;
}

bool is_baseline(const std::string& name) {
  Baseline b;
  return kBaselines.parse(name, b);
}

Predictions predict_baseline(const Dataset& ds, Baseline b, const FutureOptions& future, double accel_window_s) {
  return b == Baseline::kCa ? predict_constant_acceleration(ds, future, accel_window_s)
                            : predict_constant_velocity(ds, future);
}

Predictions predict_baseline(const Dataset& ds, const std::string& name, const FutureOptions& future,
                             double accel_window_s) {
  Baseline b;
  if (!kBaselines.parse(name, b)) throw OptionError("baseline", name, std::string("expected ") + kBaselineNames);
  return predict_baseline(ds, b, future, accel_window_s);
}

}  // namespace dgkit::metrics
