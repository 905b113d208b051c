// The statistics of a comparison table's cells: means over seeds with intervals that resample
// seeds and blocks, and paired differences to a reference method (compare_stages.hpp).
#include <algorithm>
#include <cmath>
#include <numeric>

#include "compare_stages.hpp"
#include "dgkit/core/error.hpp"

namespace dgkit::metrics {

double sample_value(const SampleResult& r, TableMetric metric) {
  switch (metric) {
    case TableMetric::kAde: return r.ade;
    case TableMetric::kFde: return r.fde;
    case TableMetric::kLongErr: return r.lon;
    case TableMetric::kLatErr: return r.lat;
    case TableMetric::kMinade: return r.minade;
    case TableMetric::kMinfde: return r.minfde;
    case TableMetric::kMissRate: return r.miss ? 1.0 : 0.0;
    case TableMetric::kBrierMinfde: return r.brier;
  }
  return Metrics::kNaN;
}

namespace detail {

using Key = FrameKey;

namespace {

// The scored frames of env in one report, as sorted keys with their values.
std::vector<std::pair<Key, double>> frames_of_env(const EvalReport& rep, const Dataset& ds, const std::string& env,
                                                  TableMetric metric) {
  std::vector<std::pair<Key, double>> out;
  const auto it = std::find(rep.group_keys.begin(), rep.group_keys.end(), env);
  if (it == rep.group_keys.end()) return out;
  const auto g = static_cast<std::uint32_t>(it - rep.group_keys.begin());
  for (const SampleResult& r : rep.samples)
    if (r.group == g) out.push_back({{ds.sequences[r.sequence].info.name, r.index}, sample_value(r, metric)});
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

void keep_keys(DomainFrames& f, const std::vector<Key>& keys) {
  DomainFrames out;
  out.rate_of = f.rate_of;
  out.values.resize(f.values.size());
  std::size_t j = 0;
  for (std::size_t i = 0; i < f.keys.size(); ++i) {
    while (j < keys.size() && keys[j] < f.keys[i]) ++j;
    if (j == keys.size() || keys[j] != f.keys[i]) continue;
    out.keys.push_back(f.keys[i]);
    for (std::size_t s = 0; s < f.values.size(); ++s) out.values[s].push_back(f.values[s][i]);
  }
  f = std::move(out);
}

std::vector<Key> common_keys(const std::vector<Key>& a, const std::vector<Key>& b) {
  std::vector<Key> out;
  std::set_intersection(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(out));
  return out;
}

std::vector<double> seed_mean(const DomainFrames& f) {
  std::vector<double> m(f.keys.size(), 0.0);
  for (const auto& v : f.values)
    for (std::size_t i = 0; i < m.size(); ++i) m[i] += v[i] / static_cast<double>(f.values.size());
  return m;
}

SeedSeries seed_series(const SeriesLayout& layout, const DomainFrames& f) {
  SeedSeries out;
  for (const auto& v : f.values) out.emplace_back(layout, v);
  return out;
}

double mean_of(const std::vector<double>& v) {
  return std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}

DomainFrames domain_frames(const std::vector<EvalReport>& seeds, const Dataset& ds, const std::string& env,
                           TableMetric metric) {
  DomainFrames f;
  for (std::size_t s = 0; s < ds.sequences.size() && !seeds.empty(); ++s)
    f.rate_of[ds.sequences[s].info.name] = seeds.front().rate_hz.at(s);
  std::vector<std::vector<std::pair<Key, double>>> per_seed;
  for (const EvalReport& rep : seeds) per_seed.push_back(frames_of_env(rep, ds, env, metric));
  if (per_seed.empty()) return f;
  for (const auto& [k, v] : per_seed[0]) f.keys.push_back(k);
  for (const auto& seed : per_seed) {  // the frames every seed scored
    std::vector<Key> keys;
    for (const auto& [k, v] : seed) keys.push_back(k);
    f.keys = common_keys(f.keys, keys);
  }
  for (const auto& seed : per_seed) {
    DomainFrames one;
    for (const auto& [k, v] : seed) one.keys.push_back(k);
    one.values.resize(1);
    for (const auto& [k, v] : seed) one.values[0].push_back(v);
    keep_keys(one, f.keys);
    f.values.push_back(std::move(one.values[0]));
  }
  return f;
}

SeriesLayout frames_layout(const DomainFrames& f) {
  SeriesLayout l;
  std::size_t run = 0;
  for (std::size_t i = 0; i < f.keys.size(); ++i) {
    ++run;
    if (i + 1 == f.keys.size() || f.keys[i + 1].first != f.keys[i].first) {
      l.add(run, f.rate_of.at(f.keys[i].first));
      run = 0;
    }
  }
  return l;
}

Interval seeded_cell_interval(const DomainFrames& f, const EvalOptions& o, std::uint64_t seed) {
  if (f.keys.empty() || o.bootstrap <= 0) return {};
  SeriesLayout layout = frames_layout(f);
  std::vector<std::size_t> block = block_lengths(layout, seed_mean(f), o.block_rule());
  const SeedSeries series = seed_series(layout, f);
  const Resampler r(std::move(layout), std::move(block), o.interval);
  return seeded_interval(r, series, nullptr, o.bootstrap, seed);
}

DiffCell paired_diff(DomainFrames a, DomainFrames b, const EvalOptions& o, std::uint64_t seed) {
  const std::vector<Key> keys = common_keys(a.keys, b.keys);
  keep_keys(a, keys);
  keep_keys(b, keys);
  DiffCell d;
  d.frames = static_cast<std::int64_t>(keys.size());
  if (keys.empty()) return d;
  std::vector<double> diff = seed_mean(a);
  const std::vector<double> mb = seed_mean(b);
  for (std::size_t i = 0; i < diff.size(); ++i) diff[i] -= mb[i];
  d.value = mean_of(diff);
  if (o.bootstrap <= 0) return d;
  SeriesLayout layout = frames_layout(a);
  std::vector<std::size_t> block = block_lengths(layout, diff, o.block_rule());
  const SeedSeries sa = seed_series(layout, a), sb = seed_series(layout, b);
  const Resampler r(std::move(layout), std::move(block), o.interval);
  d.ci = seeded_interval(r, sa, &sb, o.bootstrap, seed);
  return d;
}

CompareCell seeds_cell(const std::vector<const Metrics*>& per_seed, TableMetric metric) {
  CompareCell c;
  std::vector<double> v;
  for (const Metrics* m : per_seed) v.push_back(metric_value(*m, metric));
  c.value = mean_of(v);
  c.scored = per_seed.front()->scored;
  c.seeds = static_cast<int>(v.size());
  if (v.size() > 1) {
    double ss = 0;
    for (double x : v) ss += (x - c.value) * (x - c.value);
    c.seed_sd = std::sqrt(ss / static_cast<double>(v.size() - 1));
  }
  return c;
}

}  // namespace detail

}  // namespace dgkit::metrics
