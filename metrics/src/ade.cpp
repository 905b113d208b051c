#include "dgkit/metrics/ade.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <memory>
#include <unordered_map>

#include <tbb/parallel_for.h>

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
    const double e = std::sqrt(ex * ex + ey * ey);
    m.ade += e;
    m.lon += std::abs(g.cos_yaw * ex + g.sin_yaw * ey);   // split_along_heading(ex, ey, g.yaw)
    m.lat += std::abs(-g.sin_yaw * ex + g.cos_yaw * ey);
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
  const double fx = s.points.back().x - last.x, fy = s.points.back().y - last.y;
  m.fde = last.valid ? std::sqrt(fx * fx + fy * fy) : 0.0;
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

// One predicted mode, placed in the dataset.
struct Entry {
  std::uint32_t seq;
  std::int64_t frame;
  const PredictionSample* s;
};

enum Status : std::uint8_t { kScored = 0, kFutureIncomplete = 1, kNoValidFuture = 2 };
const char* const kReasons[] = {"", "future_incomplete", "no_valid_future"};
const char* const kTurns[] = {"left", "right", "straight", "unknown"};

// A run of consecutive frames of one sequence, scored independently of the others.
struct Chunk {
  std::size_t begin, end;  // [begin, end) into the frame-start list
  std::vector<double> h_sum;          // groups x query times
  std::vector<std::int64_t> h_n;
  std::int64_t error_line = -1;  // first bad point in this chunk
  std::string error;
};

}  // namespace

EvalReport evaluate(const Dataset& ds, const Predictions& preds, const EvalOptions& opts) {
  if (std::string e = opts.check(); !e.empty()) throw UsageError(e);
  const std::vector<double> qt = query_times(opts.future);
  const std::size_t nq = qt.size();

  // Place every predicted mode in the dataset (sequence lookups cached: files are grouped).
  std::unordered_map<std::string, std::uint32_t> seq_of;
  for (std::size_t i = 0; i < ds.sequences.size(); ++i)
    seq_of.emplace(ds.sequences[i].info.name, static_cast<std::uint32_t>(i));
  std::vector<Entry> entries;
  entries.reserve(preds.samples.size());
  const std::string* last_name = nullptr;
  std::uint32_t last_seq = 0;
  for (const auto& s : preds.samples) {
    const std::int64_t line = s.points.empty() ? 0 : s.points.front().line;
    if (!last_name || *last_name != s.sequence) {
      const auto it = seq_of.find(s.sequence);
      if (it == seq_of.end())
        throw DataError(preds.file, line, "sequence '" + s.sequence + "' is not in the dataset");
      last_name = &s.sequence;
      last_seq = it->second;
    }
    const Sequence& seq = ds.sequences[last_seq];
    if (s.index < 0 || s.index >= static_cast<std::int64_t>(seq.frames.size()))
      throw DataError(preds.file, line,
                      "frame " + std::to_string(s.index) + " is not in sequence '" + s.sequence +
                          "' (" + std::to_string(seq.frames.size()) + " frames)");
    if (s.points.empty()) throw DataError(preds.file, line, "a prediction without points");
    entries.push_back({last_seq, s.index, &s});
  }
  const auto before = [](const Entry& a, const Entry& b) {
    return a.seq != b.seq ? a.seq < b.seq : a.frame < b.frame;
  };
  if (!std::is_sorted(entries.begin(), entries.end(), before))
    std::stable_sort(entries.begin(), entries.end(), before);
  std::vector<std::size_t> starts;  // first entry of each predicted frame
  for (std::size_t i = 0; i < entries.size(); ++i)
    if (i == 0 || before(entries[i - 1], entries[i])) starts.push_back(i);
  starts.push_back(entries.size());
  const std::size_t frames_predicted = starts.size() - 1;

  // Group keys: per sequence (env, sequence) or per turn class.
  EvalReport rep;
  rep.by = opts.by;
  std::vector<std::uint32_t> seq_group(ds.sequences.size(), 0);
  if (opts.by == GroupBy::kEnv || opts.by == GroupBy::kSequence) {
    std::map<std::string, std::uint32_t> ids;
    for (const auto& seq : ds.sequences)
      ids.emplace(opts.by == GroupBy::kEnv ? seq.info.env : seq.info.name, 0);
    for (auto& [k, id] : ids) {
      id = static_cast<std::uint32_t>(rep.group_keys.size());
      rep.group_keys.push_back(k);
    }
    for (std::size_t i = 0; i < ds.sequences.size(); ++i)
      seq_group[i] = ids.at(opts.by == GroupBy::kEnv ? ds.sequences[i].info.env : ds.sequences[i].info.name);
  } else if (opts.by == GroupBy::kTurn) {
    rep.group_keys.assign(std::begin(kTurns), std::end(kTurns));
  } else {
    rep.group_keys = {""};
  }
  const std::size_t ng = rep.group_keys.size();

  // Score frames in parallel chunks; results land in fixed slots, merged in order.
  std::vector<SampleResult> results(frames_predicted);
  std::vector<std::uint8_t> status(frames_predicted, kScored);
  std::vector<Chunk> chunks;
  for (std::size_t b = 0; b < frames_predicted;) {
    std::size_t e = std::min(frames_predicted, b + 2048);
    chunks.push_back({b, e, {}, {}, -1, {}});
    b = e;
  }
  std::vector<std::unique_ptr<FutureSampler>> samplers(ds.sequences.size());
  for (std::size_t i = 0; i < ds.sequences.size(); ++i)
    samplers[i] = std::make_unique<FutureSampler>(ds.sequences[i], opts.future.max_gap_s);

  tbb::parallel_for(std::size_t{0}, chunks.size(), [&](std::size_t ci) {
    Chunk& ch = chunks[ci];
    ch.h_sum.assign(ng * nq, 0.0);
    ch.h_n.assign(ng * nq, 0);
    std::vector<FuturePoint> gt;
    std::vector<int> qi, best_qi;
    for (std::size_t f = ch.begin; f < ch.end; ++f) {
      const Entry* first = &entries[starts[f]];
      const Entry* last = &entries[starts[f + 1]];
      const std::uint32_t si = first->seq;
      const auto fi = static_cast<std::size_t>(first->frame);
      samplers[si]->sample(fi, qt, gt);
      std::uint32_t group = seq_group[si];
      if (opts.by == GroupBy::kTurn) {
        const std::string tc = turn_class(gt, opts.turn_threshold_rad);
        group = tc == "left" ? 0 : tc == "right" ? 1 : tc == "straight" ? 2 : 3;
      }
      const PredictionSample* best = first->s;
      for (const Entry* m = first; m != last; ++m)
        if (m->s->prob > best->prob || (m->s->prob == best->prob && m->s->mode < best->mode)) best = m->s;
      SampleResult& r = results[f];
      r.sequence = si;
      r.group = group;
      r.index = first->frame;
      r.modes = last - first;
      bool best_usable = false;
      double best_minade = INFINITY, minfde = INFINITY, minmax = INFINITY, prob_at_minfde = 0;
      double ade_at_minfde = 0;
      for (const Entry* m = first; m != last; ++m) {
        qi.clear();
        for (const auto& p : m->s->points) {
          // Query times are k * horizon / points: the candidate is the nearest k.
          int match = -1;
          const double kf = std::nearbyint(p.t * static_cast<double>(nq) / opts.future.horizon_s);
          if (kf >= 1 && kf <= static_cast<double>(nq)) {
            const auto q = static_cast<std::size_t>(kf) - 1;
            if (std::abs(qt[q] - p.t) <= opts.t_tolerance_s) match = static_cast<int>(q);
          }
          if (match < 0) {
            if (ch.error_line < 0) {
              ch.error_line = p.line;
              ch.error = "t " + text::format_double(p.t) + " s matches no ground-truth query time (" +
                         std::to_string(opts.future.points) + " points over " +
                         text::format_double(opts.future.horizon_s) + " s, tolerance " +
                         text::format_double(opts.t_tolerance_s) + " s)";
            }
            return;
          }
          qi.push_back(match);
        }
        const ModeErrors e = mode_errors(*m->s, qi, gt, opts.mask);
        if (!e.usable) continue;
        if (m->s == best) {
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
          prob_at_minfde = m->s->prob;
          ade_at_minfde = e.ade;
        }
        minmax = std::min(minmax, e.maxerr);
      }
      if (!best_usable) {
        status[f] = opts.mask == Mask::kValid ? kFutureIncomplete : kNoValidFuture;
        continue;
      }
      r.minfde = minfde;
      r.minade = opts.minade == MinAde::kArgoverse ? ade_at_minfde : best_minade;
      r.brier = minfde + (1.0 - prob_at_minfde) * (1.0 - prob_at_minfde);
      r.miss = (opts.miss == Miss::kFde ? minfde : minmax) > opts.miss_threshold_m;
      for (std::size_t k = 0; k < best_qi.size(); ++k) {
        const auto q = static_cast<std::size_t>(best_qi[k]);
        if (!gt[q].valid) continue;
        const double ex = best->points[k].x - gt[q].x, ey = best->points[k].y - gt[q].y;
        ch.h_sum[group * nq + q] += std::sqrt(ex * ex + ey * ey);
        ++ch.h_n[group * nq + q];
      }
    }
  });
  for (const auto& ch : chunks)  // the first error in dataset order
    if (ch.error_line >= 0) throw DataError(preds.file, ch.error_line, ch.error);

  // Merge in dataset order.
  std::vector<Accum> acc(ng);
  Accum all;
  all.h_sum.assign(nq, 0.0);
  all.h_n.assign(nq, 0);
  for (auto& a : acc) {
    a.h_sum.assign(nq, 0.0);
    a.h_n.assign(nq, 0);
  }
  for (const auto& ch : chunks)
    for (std::size_t g = 0; g < ng; ++g)
      for (std::size_t q = 0; q < nq; ++q) {
        acc[g].h_sum[q] += ch.h_sum[g * nq + q];
        acc[g].h_n[q] += ch.h_n[g * nq + q];
        all.h_sum[q] += ch.h_sum[g * nq + q];
        all.h_n[q] += ch.h_n[g * nq + q];
      }
  std::size_t scored = 0;
  for (std::size_t f = 0; f < frames_predicted; ++f) {
    if (status[f] != kScored) {
      ++all.skipped[kReasons[status[f]]];
      ++acc[results[f].group].skipped[kReasons[status[f]]];
      continue;
    }
    results[scored++] = results[f];
  }
  results.resize(scored);
  rep.samples = std::move(results);
  for (const auto& r : rep.samples) {
    all.samples.push_back(&r);
    all.k = std::max(all.k, r.modes);
    acc[r.group].samples.push_back(&r);
    acc[r.group].k = std::max(acc[r.group].k, r.modes);
  }
  rep.all = finish(all, qt, opts, opts.seed);
  if (opts.by != GroupBy::kNone) {
    std::uint64_t g_seed = opts.seed;
    for (std::size_t g = 0; g < ng; ++g) {
      ++g_seed;
      if (acc[g].samples.empty() && acc[g].skipped.empty()) continue;  // a group nobody predicted
      rep.groups[rep.group_keys[g]] = finish(acc[g], qt, opts, g_seed);
    }
  }
  std::size_t frames = 0;
  for (const auto& seq : ds.sequences) frames += seq.frames.size();
  rep.frames_without_prediction = static_cast<std::int64_t>(frames - frames_predicted);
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

Predictions predict_constant_acceleration(const Dataset& ds, const FutureOptions& future, double accel_window_s) {
  if (std::string e = accel_window_rule(accel_window_s); !e.empty())
    throw UsageError("accel window = " + std::to_string(accel_window_s) + " s: " + e);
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

bool is_baseline(const std::string& name) { return name == "cv" || name == "ca"; }

Predictions predict_baseline(const Dataset& ds, const std::string& name, const FutureOptions& future,
                             double accel_window_s) {
  if (name == "cv") return predict_constant_velocity(ds, future);
  if (name == "ca") return predict_constant_acceleration(ds, future, accel_window_s);
  throw UsageError("--baseline: expected " + std::string(kBaselineNames) + ", got '" + name + "'");
}

}  // namespace dgkit::metrics
