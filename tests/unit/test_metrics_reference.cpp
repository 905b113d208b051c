// evaluate() against a straightforward reference on randomized datasets: several sequences at a
// constant or a jittered rate, with gaps and tilted frames, predictions for some frames only,
// one to three modes with tied probabilities, partial futures, times off the grid within the
// tolerance, in file order or shuffled. Every figure must be the reference's, bit for bit.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>

#include "dgkit/core/future.hpp"
#include "dgkit/core/pose.hpp"
#include "dgkit/metrics/ade.hpp"

using namespace dgkit;
using namespace dgkit::metrics;

namespace {

// A sequence of n frames from t0_ns, step_s apart (jittered by up to ±20 % when jitter), with a
// gap of 0.5-1.5 s after about one frame in 25 when gaps; roll and pitch when tilt.
Sequence random_sequence(std::mt19937_64& rng, const std::string& name, int n, double step_s, bool jitter, bool gaps,
                         bool tilt) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Sequence seq;
  seq.info.name = name;
  seq.info.env = rng() % 2 ? "rain" : "sun";
  double x = 10 * u(rng), y = 10 * u(rng), yaw = 6 * u(rng) - 3, v = 5 + 5 * u(rng);
  std::int64_t t = 1'600'000'000'000'000'000LL + static_cast<std::int64_t>(rng() % 1000000);
  for (int i = 0; i < n; ++i) {
    Frame f;
    f.index = i;
    f.t_ns = t;
    f.p = {x, y, u(rng)};
    f.yaw = wrap_angle(yaw);
    if (tilt) f.roll = 0.05 * (u(rng) - 0.5), f.pitch = 0.05 * (u(rng) - 0.5);
    f.v = {v * std::cos(yaw), v * std::sin(yaw), 0};
    f.speed = v;
    seq.frames.push_back(f);
    double dt = step_s * (jitter ? 0.8 + 0.4 * u(rng) : 1.0);
    if (gaps && rng() % 25 == 0) dt += 0.5 + u(rng);
    t += std::llround(dt * 1e9);
    x += v * std::cos(yaw) * dt, y += v * std::sin(yaw) * dt;
    yaw += (u(rng) - 0.5) * 3.0 * dt;
    v = std::max(0.0, v + u(rng) - 0.5);
  }
  seq.info.frames = n;
  return seq;
}

Dataset random_dataset(std::mt19937_64& rng) {
  Dataset ds;
  const int sequences = 2 + static_cast<int>(rng() % 4);
  for (int s = 0; s < sequences; ++s) {
    const double step = std::vector<double>{0.1, 0.0625, 0.05, 0.137}[rng() % 4];
    const int n = 20 + static_cast<int>(rng() % 200);
    ds.sequences.push_back(random_sequence(rng, "q" + std::to_string(sequences - s), n, step, rng() % 3 == 0,
                                           rng() % 3 == 0, rng() % 2 == 0));
  }
  return ds;
}

Predictions random_predictions(std::mt19937_64& rng, const Dataset& ds, const std::vector<double>& qt) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Predictions p;
  p.file = "mem";
  p.has_modes = true;
  for (const auto& seq : ds.sequences)
    for (const auto& f : seq.frames) {
      if (rng() % 5 == 0) continue;  // a frame without prediction
      const int modes = 1 + static_cast<int>(rng() % 3);
      for (int m = 0; m < modes; ++m) {
        const double prob = modes == 1 ? 1.0 : rng() % 4 == 0 ? 0.5 : u(rng);
        PredictionSample smp{seq.info.name, f.index, m, prob, {}};
        const bool partial = rng() % 6 == 0;
        for (std::size_t k = 0; k < qt.size(); ++k) {
          if (partial && k + 1 < qt.size() && rng() % 3 == 0) continue;
          const double t = qt[k] + (rng() % 3 == 0 ? 4e-4 * (u(rng) - 0.5) : 0.0);
          smp.points.push_back({t, f.speed * qt[k] + 2 * (u(rng) - 0.5), 2 * (u(rng) - 0.5), 0});
        }
        p.samples.push_back(std::move(smp));
      }
    }
  if (rng() % 2) std::shuffle(p.samples.begin(), p.samples.end(), rng);
  return p;
}

// The reference: future_of per frame, each point's nearest query time by search, sums in order.
struct Reference {
  std::vector<SampleResult> samples;
  std::map<std::string, std::int64_t> skipped;
  std::vector<double> h_sum;
  std::vector<std::int64_t> h_n;
};

struct Errors {
  bool usable = false;
  double ade = 0, fde = 0, maxerr = 0, lon = 0, lat = 0, dx = 0, dy = 0;
};

Errors errors_of(const PredictionSample& s, const std::vector<FuturePoint>& gt, const std::vector<double>& qt,
                 const EvalOptions& o, std::vector<double>* point_err = nullptr) {
  Errors r;
  int valid = 0;
  const FuturePoint* last = nullptr;
  for (const PredictionPoint& p : s.points) {
    std::size_t q = 0;
    for (std::size_t k = 1; k < qt.size(); ++k)
      if (std::abs(qt[k] - p.t) < std::abs(qt[q] - p.t)) q = k;
    EXPECT_LE(std::abs(qt[q] - p.t), o.t_tolerance_s);
    last = &gt[q];
    if (point_err) point_err->push_back(gt[q].valid ? 0.0 : -1.0);
    if (!gt[q].valid) continue;
    const double ex = p.x - gt[q].x, ey = p.y - gt[q].y, e = std::sqrt(ex * ex + ey * ey);
    if (point_err) point_err->back() = e;
    r.ade += e;
    r.lon += std::abs(gt[q].cos_yaw * ex + gt[q].sin_yaw * ey);
    r.lat += std::abs(-gt[q].sin_yaw * ex + gt[q].cos_yaw * ey);
    r.dx += std::abs(ex);
    r.dy += std::abs(ey);
    r.maxerr = std::max(r.maxerr, e);
    ++valid;
  }
  r.usable = o.mask == Mask::kValid ? last->valid : valid > 0;
  if (!r.usable) return r;
  const double n = o.mask == Mask::kValid ? valid : static_cast<double>(s.points.size());
  r.ade /= n, r.lon /= n, r.lat /= n, r.dx /= n, r.dy /= n;
  const double fx = s.points.back().x - last->x, fy = s.points.back().y - last->y;
  r.fde = last->valid ? std::sqrt(fx * fx + fy * fy) : 0.0;
  return r;
}

std::uint32_t group_of(const Dataset& ds, std::size_t seq, const std::vector<FuturePoint>& gt, const EvalOptions& o) {
  if (o.by == GroupBy::kTurn) {
    const std::vector<std::string> names = kTurnClasses.names();
    return static_cast<std::uint32_t>(std::find(names.begin(), names.end(), turn_class(gt, o.turn_threshold_rad)) -
                                      names.begin());
  }
  if (o.by == GroupBy::kNone) return 0;
  std::vector<std::string> keys;
  for (const auto& s : ds.sequences) keys.push_back(o.by == GroupBy::kEnv ? s.info.env : s.info.name);
  std::sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
  const std::string& key = o.by == GroupBy::kEnv ? ds.sequences[seq].info.env : ds.sequences[seq].info.name;
  return static_cast<std::uint32_t>(std::find(keys.begin(), keys.end(), key) - keys.begin());
}

// One predicted frame: its modes in file order.
void score(const Dataset& ds, std::size_t seq, std::int64_t i, const std::vector<const PredictionSample*>& modes,
           const std::vector<double>& qt, const EvalOptions& o, Reference& ref) {
  const auto gt = future_of(ds.sequences[seq], static_cast<std::size_t>(i), qt, o.future.max_gap_s);
  SampleResult r;
  r.sequence = static_cast<std::uint32_t>(seq), r.index = i, r.group = group_of(ds, seq, gt, o);
  r.modes = static_cast<std::int64_t>(modes.size());
  const PredictionSample* best = modes[0];
  for (const auto* m : modes)
    if (m->prob > best->prob || (m->prob == best->prob && m->mode < best->mode)) best = m;
  std::vector<double> best_err;
  const Errors b = errors_of(*best, gt, qt, o, &best_err);
  if (!b.usable) {
    ++ref.skipped[o.mask == Mask::kValid ? "future_incomplete" : "no_valid_future"];
    return;
  }
  r.ade = b.ade, r.fde = b.fde, r.lon = b.lon, r.lat = b.lat, r.dx = b.dx, r.dy = b.dy;
  double min_ade = INFINITY, minfde = INFINITY, minmax = INFINITY, prob = 0, ade_at = 0;
  for (const auto* m : modes) {
    const Errors e = errors_of(*m, gt, qt, o);
    if (!e.usable) continue;
    min_ade = std::min(min_ade, e.ade), minmax = std::min(minmax, e.maxerr);
    if (e.fde < minfde) minfde = e.fde, prob = m->prob, ade_at = e.ade;
  }
  r.minfde = minfde;
  r.minade = o.minade == MinAde::kArgoverse ? ade_at : min_ade;
  r.brier = minfde + (1.0 - prob) * (1.0 - prob);
  r.miss = (o.miss == Miss::kFde ? minfde : minmax) > o.miss_threshold_m;
  const std::size_t nq = qt.size();
  for (std::size_t k = 0; k < best->points.size(); ++k) {
    if (best_err[k] < 0) continue;
    std::size_t q = 0;
    for (std::size_t c = 1; c < nq; ++c)
      if (std::abs(qt[c] - best->points[k].t) < std::abs(qt[q] - best->points[k].t)) q = c;
    ref.h_sum[r.group * nq + q] += best_err[k];
    ++ref.h_n[r.group * nq + q];
  }
  ref.samples.push_back(r);
}

Reference reference(const Dataset& ds, const Predictions& preds, const EvalOptions& o, std::size_t groups) {
  const std::vector<double> qt = grid_times(o.future, o.grid);
  Reference ref;
  ref.h_sum.assign(groups * qt.size(), 0.0);
  ref.h_n.assign(groups * qt.size(), 0);
  for (std::size_t s = 0; s < ds.sequences.size(); ++s)
    for (const Frame& f : ds.sequences[s].frames) {
      std::vector<const PredictionSample*> modes;
      for (const auto& smp : preds.samples)
        if (smp.sequence == ds.sequences[s].info.name && smp.index == f.index) modes.push_back(&smp);
      if (!modes.empty()) score(ds, s, f.index, modes, qt, o, ref);
    }
  return ref;
}

bool same(double a, double b) { return (std::isnan(a) && std::isnan(b)) || a == b; }

// The figures of the samples of group g (all groups: g < 0), as finish() reports them.
void expect_metrics(const Metrics& m, const Reference& ref, int g, std::size_t nq) {
  std::vector<const SampleResult*> v;
  for (const auto& r : ref.samples)
    if (g < 0 || static_cast<int>(r.group) == g) v.push_back(&r);
  ASSERT_EQ(m.scored, static_cast<std::int64_t>(v.size()));
  const auto mean = [&](double SampleResult::*field) {
    double s = 0;
    for (const auto* r : v) s += r->*field;
    return s / static_cast<double>(v.size());
  };
  if (v.empty()) return;
  EXPECT_TRUE(same(m.ade, mean(&SampleResult::ade)) && same(m.fde, mean(&SampleResult::fde)));
  EXPECT_TRUE(same(m.long_err, mean(&SampleResult::lon)) && same(m.lat_err, mean(&SampleResult::lat)));
  EXPECT_TRUE(same(m.dx_err, mean(&SampleResult::dx)) && same(m.dy_err, mean(&SampleResult::dy)));
  EXPECT_TRUE(same(m.minade, mean(&SampleResult::minade)) && same(m.minfde, mean(&SampleResult::minfde)));
  EXPECT_TRUE(same(m.brier_minfde, mean(&SampleResult::brier)));
  std::int64_t misses = 0, k = 0;
  for (const auto* r : v) misses += r->miss, k = std::max(k, r->modes);
  EXPECT_TRUE(same(m.miss_rate, static_cast<double>(misses) / static_cast<double>(v.size())));
  EXPECT_EQ(m.k, k);
  for (std::size_t q = 0; q < nq && g < 0; ++q) {
    double sum = 0;
    std::int64_t n = 0;
    for (std::size_t c = q; c < ref.h_sum.size(); c += nq) sum += ref.h_sum[c], n += ref.h_n[c];
    EXPECT_EQ(m.horizon_n[q], n);
    if (n > 0) {
      EXPECT_TRUE(same(m.horizon_err[q], sum / static_cast<double>(n))) << "query " << q;
    }
  }
}

}  // namespace

TEST(MetricsReference, EvaluateIsTheStraightforwardComputationBitForBit) {
  for (int c = 0; c < 48; ++c) {
    SCOPED_TRACE("case " + std::to_string(c));
    std::mt19937_64 rng(7000 + static_cast<std::uint64_t>(c));
    EvalOptions o;
    o.by = static_cast<GroupBy>(c % 4);
    o.mask = (c / 4) % 2 ? Mask::kL5kit : Mask::kValid;
    o.minade = (c / 8) % 2 ? MinAde::kNuscenes : MinAde::kArgoverse;
    o.miss = (c / 16) % 2 ? Miss::kMax : Miss::kFde;
    if (c % 3 == 1) {
      o.future.points = 8 + static_cast<int>(rng() % 20);
      o.future.horizon_s = 1.5 + 0.5 * static_cast<double>(rng() % 5);
    }
    const Dataset ds = random_dataset(rng);
    const Predictions preds = random_predictions(rng, ds, grid_times(o.future, o.grid));
    const EvalReport rep = evaluate(ds, preds, o);
    const Reference ref = reference(ds, preds, o, rep.group_keys.size());
    ASSERT_EQ(rep.samples.size(), ref.samples.size());
    for (std::size_t i = 0; i < ref.samples.size(); ++i) {
      const SampleResult &a = rep.samples[i], &b = ref.samples[i];
      ASSERT_EQ(a.sequence, b.sequence);
      ASSERT_EQ(a.index, b.index);
      ASSERT_EQ(a.group, b.group) << "frame " << a.index;
      ASSERT_EQ(a.modes, b.modes);
      ASSERT_EQ(a.miss, b.miss);
      for (auto f : {&SampleResult::ade, &SampleResult::fde, &SampleResult::lon, &SampleResult::lat, &SampleResult::dx,
                     &SampleResult::dy, &SampleResult::minade, &SampleResult::minfde, &SampleResult::brier})
        ASSERT_TRUE(same(a.*f, b.*f)) << "sequence " << a.sequence << " frame " << a.index;
    }
    EXPECT_EQ(rep.all.skipped_by_reason, ref.skipped);
    const std::size_t nq = grid_times(o.future, o.grid).size();
    expect_metrics(rep.all, ref, -1, nq);
    for (std::size_t g = 0; g < rep.group_keys.size() && o.by != GroupBy::kNone; ++g)
      if (rep.groups.count(rep.group_keys[g]))
        expect_metrics(rep.groups.at(rep.group_keys[g]), ref, static_cast<int>(g), nq);
  }
}

// The sampler's paths (prepared stretches, runs of frames at a constant rate through SIMD lanes,
// frames outside what it prepared) give future_of's points.
TEST(MetricsReference, FutureSamplerGivesFutureOfPoints) {
  std::mt19937_64 rng(99);
  for (bool jitter : {false, true})
    for (bool tilt : {false, true}) {
      const Sequence seq = random_sequence(rng, "s", 300, 0.1, jitter, false, tilt);
      const std::vector<double> qt = query_times({});
      FutureSampler sampler(seq, 0.3, 40, 120, 3.0);  // prepared: frames 40 .. about 150
      std::vector<FuturePoint> run[7], one;
      std::vector<std::size_t> starts;  // forwards, then backwards (what a sampler remembers goes stale)
      for (std::size_t i = 0; i + 7 <= seq.frames.size(); i += 7) starts.push_back(i);
      for (std::size_t i = seq.frames.size() - 7; i >= 13; i -= 13) starts.push_back(i);
      for (std::size_t i : starts) {
        sampler.sample_without_yaw(i, 7, qt, run);
        for (std::size_t m = 0; m < 7; ++m) {
          const auto want = future_of(seq, i + m, qt, 0.3);
          sampler.sample(i + m, qt, one);
          ASSERT_EQ(run[m].size(), want.size());
          for (std::size_t k = 0; k < want.size(); ++k) {
            SCOPED_TRACE("frame " + std::to_string(i + m) + " point " + std::to_string(k));
            EXPECT_EQ(run[m][k].valid, want[k].valid);
            EXPECT_EQ(run[m][k].t, want[k].t);
            EXPECT_EQ(run[m][k].x, want[k].x);
            EXPECT_EQ(run[m][k].y, want[k].y);
            EXPECT_EQ(run[m][k].cos_yaw, want[k].cos_yaw);
            EXPECT_EQ(run[m][k].sin_yaw, want[k].sin_yaw);
            EXPECT_EQ(std::signbit(one[k].yaw), std::signbit(want[k].yaw));
            EXPECT_EQ(one[k].yaw, want[k].yaw);
            EXPECT_EQ(one[k].cos_yaw, want[k].cos_yaw);
          }
        }
      }
    }
}
