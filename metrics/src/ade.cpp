#include "dgkit/metrics/ade.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <unordered_map>

#include "dgkit/core/error.hpp"
#include "dgkit/core/text.hpp"

namespace dgkit::metrics {

bool parse_group_by(const std::string& s, GroupBy& out) {
  if (s == "none" || s.empty()) out = GroupBy::kNone;
  else if (s == "env") out = GroupBy::kEnv;
  else if (s == "sequence") out = GroupBy::kSequence;
  else if (s == "turn") out = GroupBy::kTurn;
  else return false;
  return true;
}

std::string to_string(GroupBy g) {
  switch (g) {
    case GroupBy::kNone: return "none";
    case GroupBy::kEnv: return "env";
    case GroupBy::kSequence: return "sequence";
    case GroupBy::kTurn: return "turn";
  }
  return "?";
}

bool parse_mask(const std::string& s, Mask& out) {
  if (s == "valid") out = Mask::kValid;
  else if (s == "l5kit") out = Mask::kL5kit;
  else return false;
  return true;
}

std::string to_string(Mask m) { return m == Mask::kValid ? "valid" : "l5kit"; }

std::string EvalOptions::check() const {
  if (std::string e = future.check(); !e.empty()) return e;
  if (!(t_tolerance_s > 0.0) || !std::isfinite(t_tolerance_s))
    return "--t-tolerance: expected a positive number of seconds";
  if (!(miss_threshold_m > 0.0) || !std::isfinite(miss_threshold_m))
    return "--miss-threshold: expected a positive distance in metres";
  if (!(turn_threshold_rad > 0.0) || !std::isfinite(turn_threshold_rad))
    return "--turn-deg: expected a positive angle";
  if (bootstrap < 0 || bootstrap > 100000) return "--bootstrap: expected 0..100000 resamples";
  return {};
}

std::string turn_class(const std::vector<FuturePoint>& future, double threshold_rad) {
  for (auto it = future.rbegin(); it != future.rend(); ++it) {
    if (!it->valid) continue;
    if (it->yaw > threshold_rad) return "left";
    if (it->yaw < -threshold_rad) return "right";
    return "straight";
  }
  return "unknown";
}

namespace {

// Errors of one mode against the frame's future at the query times.
struct ModeErrors {
  bool usable = false;  // has a valid final point (mask valid) or any valid point (l5kit)
  double ade = 0, fde = 0, maxerr = 0, lon = 0, lat = 0, dx = 0, dy = 0;
};

ModeErrors mode_errors(const PredictionSample& s, const std::vector<int>& qi,
                       const std::vector<FuturePoint>& gt, Mask mask) {
  ModeErrors m;
  int valid = 0;
  for (std::size_t k = 0; k < qi.size(); ++k) {
    const FuturePoint& g = gt[static_cast<std::size_t>(qi[k])];
    if (!g.valid) continue;
    const double ex = s.points[k].x - g.x, ey = s.points[k].y - g.y;
    const double e = std::hypot(ex, ey);
    const LonLat ll = split_along_heading(ex, ey, g.yaw);
    m.ade += e;
    m.lon += std::abs(ll.lon);
    m.lat += std::abs(ll.lat);
    m.dx += std::abs(ex);
    m.dy += std::abs(ey);
    m.maxerr = std::max(m.maxerr, e);
    ++valid;
  }
  const FuturePoint& last = gt[static_cast<std::size_t>(qi.back())];
  m.usable = mask == Mask::kValid ? last.valid : valid > 0;
  if (!m.usable) return m;
  const double n = mask == Mask::kValid ? valid : static_cast<double>(qi.size());
  m.ade /= n;
  m.lon /= n;
  m.lat /= n;
  m.dx /= n;
  m.dy /= n;
  m.fde = last.valid ? std::hypot(s.points.back().x - last.x, s.points.back().y - last.y) : 0.0;
  return m;
}

struct Accum {
  std::vector<const SampleResult*> samples;
  std::map<std::string, std::int64_t> skipped;
  std::int64_t k = 0;
  std::vector<double> h_sum;
  std::vector<std::int64_t> h_n;
};

double mean_of(const std::vector<const SampleResult*>& v, double SampleResult::*field) {
  double s = 0;
  for (const auto* r : v) s += r->*field;
  return s / static_cast<double>(v.size());
}

Interval percentile_ci(std::vector<double> means) {
  if (means.empty()) return {};
  std::sort(means.begin(), means.end());
  const auto at = [&](double q) {
    const double pos = q * static_cast<double>(means.size() - 1);
    const auto lo = static_cast<std::size_t>(std::floor(pos));
    const auto hi = std::min(lo + 1, means.size() - 1);
    return means[lo] + (pos - static_cast<double>(lo)) * (means[hi] - means[lo]);
  };
  return {at(0.025), at(0.975)};
}

Metrics finish(const Accum& a, const std::vector<double>& qt, const EvalOptions& o,
               std::uint64_t seed) {
  Metrics m;
  m.scored = static_cast<std::int64_t>(a.samples.size());
  for (const auto& [why, n] : a.skipped) m.skipped += n;
  m.skipped_by_reason = a.skipped;
  m.k = a.k;
  m.horizon_t = qt;
  m.horizon_err.assign(qt.size(), Metrics::kNaN);
  m.horizon_n = a.h_n;
  if (m.horizon_n.empty()) m.horizon_n.assign(qt.size(), 0);
  for (std::size_t i = 0; i < a.h_sum.size(); ++i)
    if (a.h_n[i] > 0) m.horizon_err[i] = a.h_sum[i] / static_cast<double>(a.h_n[i]);
  if (a.samples.empty()) return m;
  m.ade = mean_of(a.samples, &SampleResult::ade);
  m.fde = mean_of(a.samples, &SampleResult::fde);
  m.long_err = mean_of(a.samples, &SampleResult::lon);
  m.lat_err = mean_of(a.samples, &SampleResult::lat);
  m.dx_err = mean_of(a.samples, &SampleResult::dx);
  m.dy_err = mean_of(a.samples, &SampleResult::dy);
  m.minade = mean_of(a.samples, &SampleResult::minade);
  m.minfde = mean_of(a.samples, &SampleResult::minfde);
  m.brier_minfde = mean_of(a.samples, &SampleResult::brier);
  std::int64_t misses = 0;
  for (const auto* r : a.samples) misses += r->miss ? 1 : 0;
  m.miss_rate = static_cast<double>(misses) / static_cast<double>(a.samples.size());
  if (o.bootstrap > 0) {
    std::mt19937_64 rng(seed);
    std::uniform_int_distribution<std::size_t> pick(0, a.samples.size() - 1);
    std::vector<double> ade, fde, minade, minfde;
    const double n = static_cast<double>(a.samples.size());
    for (int b = 0; b < o.bootstrap; ++b) {
      double s1 = 0, s2 = 0, s3 = 0, s4 = 0;
      for (std::size_t i = 0; i < a.samples.size(); ++i) {
        const SampleResult* r = a.samples[pick(rng)];
        s1 += r->ade;
        s2 += r->fde;
        s3 += r->minade;
        s4 += r->minfde;
      }
      ade.push_back(s1 / n);
      fde.push_back(s2 / n);
      minade.push_back(s3 / n);
      minfde.push_back(s4 / n);
    }
    m.ade_ci = percentile_ci(std::move(ade));
    m.fde_ci = percentile_ci(std::move(fde));
    m.minade_ci = percentile_ci(std::move(minade));
    m.minfde_ci = percentile_ci(std::move(minfde));
  }
  return m;
}

}  // namespace

EvalReport evaluate(const Dataset& ds, const Predictions& preds, const EvalOptions& opts) {
  if (std::string e = opts.check(); !e.empty()) throw UsageError(e);
  const std::vector<double> qt = query_times(opts.future);

  // Predictions of each frame (all modes), indexed by sequence and frame.
  std::unordered_map<std::string, std::size_t> seq_of;
  for (std::size_t i = 0; i < ds.sequences.size(); ++i) seq_of.emplace(ds.sequences[i].info.name, i);
  std::vector<std::vector<std::vector<const PredictionSample*>>> by_frame(ds.sequences.size());
  for (std::size_t i = 0; i < ds.sequences.size(); ++i) by_frame[i].resize(ds.sequences[i].frames.size());
  std::size_t predicted = 0;
  for (const auto& s : preds.samples) {
    const std::int64_t line = s.points.empty() ? 0 : s.points.front().line;
    const auto it = seq_of.find(s.sequence);
    if (it == seq_of.end())
      throw DataError(preds.file, line, "sequence '" + s.sequence + "' is not in the dataset");
    const Sequence& seq = ds.sequences[it->second];
    if (s.index < 0 || s.index >= static_cast<std::int64_t>(seq.frames.size()))
      throw DataError(preds.file, line,
                      "frame " + std::to_string(s.index) + " is not in sequence '" + s.sequence +
                          "' (" + std::to_string(seq.frames.size()) + " frames)");
    auto& slot = by_frame[it->second][static_cast<std::size_t>(s.index)];
    if (slot.empty()) ++predicted;
    slot.push_back(&s);
  }

  EvalReport rep;
  rep.by = opts.by;
  rep.samples.reserve(predicted);
  // Group keys and their accumulators ("" = all).
  std::map<std::string, Accum> acc;
  Accum& all = acc[""];
  std::vector<std::pair<std::string, std::size_t>> sample_group;  // group name, sample index
  std::vector<int> qi;
  const auto skip = [&](const std::string& group, const std::string& why) {
    ++all.skipped[why];
    if (opts.by != GroupBy::kNone) ++acc["g:" + group].skipped[why];
  };
  for (std::size_t si = 0; si < ds.sequences.size(); ++si) {
    const Sequence& seq = ds.sequences[si];
    for (std::size_t fi = 0; fi < seq.frames.size(); ++fi) {
      const auto& modes = by_frame[si][fi];
      if (modes.empty()) continue;
      const auto gt = future_of(seq, fi, qt, opts.future.max_gap_s);
      const std::string group = opts.by == GroupBy::kEnv        ? seq.info.env
                                : opts.by == GroupBy::kSequence ? seq.info.name
                                : opts.by == GroupBy::kTurn ? turn_class(gt, opts.turn_threshold_rad)
                                                            : std::string();
      const PredictionSample* best = modes.front();
      for (const auto* m : modes)
        if (m->prob > best->prob || (m->prob == best->prob && m->mode < best->mode)) best = m;
      SampleResult r;
      r.sequence = seq.info.name;
      r.index = static_cast<std::int64_t>(fi);
      r.group = group;
      r.modes = static_cast<std::int64_t>(modes.size());
      bool best_usable = false;
      double best_minade = INFINITY, minfde = INFINITY, minmax = INFINITY, prob_at_minfde = 0;
      double ade_at_minfde = 0;
      std::vector<int> best_qi;
      for (const auto* m : modes) {
        qi.clear();
        for (const auto& p : m->points) {
          int match = -1;
          for (std::size_t q = 0; q < qt.size(); ++q)
            if (std::abs(qt[q] - p.t) <= opts.t_tolerance_s) match = static_cast<int>(q);
          if (match < 0)
            throw DataError(preds.file, p.line,
                            "t " + text::format_double(p.t) + " s matches no ground-truth query time (" +
                                std::to_string(opts.future.points) + " points over " +
                                text::format_double(opts.future.horizon_s) + " s, tolerance " +
                                text::format_double(opts.t_tolerance_s) + " s)");
          qi.push_back(match);
        }
        const ModeErrors e = mode_errors(*m, qi, gt, opts.mask);
        if (!e.usable) continue;
        if (m == best) {
          best_usable = true;
          r.ade = e.ade;
          r.fde = e.fde;
          r.lon = e.lon;
          r.lat = e.lat;
          r.dx = e.dx;
          r.dy = e.dy;
          best_qi = qi;
        }
        best_minade = std::min(best_minade, e.ade);
        if (e.fde < minfde) {
          minfde = e.fde;
          prob_at_minfde = m->prob;
          ade_at_minfde = e.ade;
        }
        minmax = std::min(minmax, e.maxerr);
      }
      if (!best_usable) {
        skip(group, opts.mask == Mask::kValid ? "future_incomplete" : "no_valid_future");
        continue;
      }
      r.minfde = minfde;
      r.minade = opts.minade == MinAde::kArgoverse ? ade_at_minfde : best_minade;
      r.brier = minfde + (1.0 - prob_at_minfde) * (1.0 - prob_at_minfde);
      r.miss = (opts.miss == Miss::kFde ? minfde : minmax) > opts.miss_threshold_m;
      // Error against horizon, most probable mode.
      for (Accum* a : {&all, opts.by != GroupBy::kNone ? &acc["g:" + group] : nullptr}) {
        if (!a) continue;
        if (a->h_sum.empty()) {
          a->h_sum.assign(qt.size(), 0.0);
          a->h_n.assign(qt.size(), 0);
        }
        a->k = std::max(a->k, r.modes);
        for (std::size_t k = 0; k < best_qi.size(); ++k) {
          const FuturePoint& g = gt[static_cast<std::size_t>(best_qi[k])];
          if (!g.valid) continue;
          a->h_sum[static_cast<std::size_t>(best_qi[k])] +=
              std::hypot(best->points[k].x - g.x, best->points[k].y - g.y);
          ++a->h_n[static_cast<std::size_t>(best_qi[k])];
        }
      }
      rep.samples.push_back(std::move(r));
    }
  }
  for (const auto& r : rep.samples) {
    all.samples.push_back(&r);
    if (opts.by != GroupBy::kNone) acc["g:" + r.group].samples.push_back(&r);
  }
  rep.all = finish(all, qt, opts, opts.seed);
  std::uint64_t g_seed = opts.seed;
  for (const auto& [key, a] : acc)
    if (!key.empty()) rep.groups[key.substr(2)] = finish(a, qt, opts, ++g_seed);
  std::size_t frames = 0;
  for (const auto& seq : ds.sequences) frames += seq.frames.size();
  rep.frames_without_prediction = static_cast<std::int64_t>(frames - predicted);
  return rep;
}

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

}  // namespace dgkit::metrics
