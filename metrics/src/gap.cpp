// The domain gap: each domain's metric over the reference environment's, per method, with
// intervals paired where the drives are (gap.hpp). The frames, their layouts and the seeds come
// from compare's statistics (compare_stages.hpp), the draws from bootstrap.hpp.
#include "dgkit/metrics/gap.hpp"

#include <algorithm>
#include <cmath>
#include <set>

#include "compare_stages.hpp"
#include "dgkit/core/error.hpp"
#include "dgkit/core/text.hpp"

namespace dgkit::metrics {

namespace {

using detail::DomainFrames;

using FramesOf = std::map<std::pair<std::string, std::string>, DomainFrames>;  // (method, env)

// Every run's frames per environment; the methods in order of first appearance.
FramesOf collect(const ScoredRuns& scored, TableMetric metric, std::vector<std::string>& methods) {
  FramesOf out;
  for (std::size_t i = 0; i < scored.runs.size(); ++i) {
    const RunSpec& r = scored.runs[i];
    if (std::find(methods.begin(), methods.end(), r.method) == methods.end()) methods.push_back(r.method);
    for (const auto& [env, m] : scored.report(i).groups) {
      auto f = detail::domain_frames(scored.seeds[i], scored.datasets.at(r.dataset), env, metric);
      if (!out.emplace(std::make_pair(r.method, env), std::move(f)).second)
        throw UsageError("gap: method '" + r.method + "' has two runs on domain '" + env +
                         "' (give a method's seeds as one run: METHOD,DATASET,P1.csv+P2.csv)");
    }
  }
  return out;
}

// Every frame of dom is a frame of ref (the drives are paired).
bool covers(const DomainFrames& ref, const DomainFrames& dom) {
  return !dom.keys.empty() && std::includes(ref.keys.begin(), ref.keys.end(), dom.keys.begin(), dom.keys.end());
}

// The two parts of a ratio: the domain's frames (numerator) and the reference's (denominator).
struct RatioParts {
  DomainFrames num, den;
};

// (mean over seeds of the numerator's frame mean) / (the same of the denominator).
double ratio_of(const RatioParts& p) {
  return detail::mean_of(detail::seed_mean(p.num)) / detail::mean_of(detail::seed_mean(p.den));
}

// Each frame's influence on a ratio r = n / d of means: n_i / d on the numerator's frames and
// -r d_i / d on the denominator's. The blocks are sized on these series, as compare sizes a
// difference's blocks on the difference series.
struct Influence {
  std::vector<double> num, den;
};
Influence influence(const RatioParts& p, double r) {
  const std::vector<double> n = detail::seed_mean(p.num), d = detail::seed_mean(p.den);
  const double dbar = detail::mean_of(d);
  Influence out;
  for (double v : n) out.num.push_back(v / dbar);
  for (double v : d) out.den.push_back(-r * v / dbar);
  return out;
}

void subtract(std::vector<double>& a, const std::vector<double>& b) {
  for (std::size_t i = 0; i < a.size(); ++i) a[i] -= b[i];
}

Resampler resampler(const SeriesLayout& layout, const std::vector<double>& series, const EvalOptions& o) {
  return Resampler(layout, block_lengths(layout, series, o.block_rule()), o.interval);
}

// One side of a ratio's draws (same: the seeds drawn once for both parts).
RatioSide side(const SeriesLayout& num, const SeriesLayout& den, const RatioParts& p, bool same) {
  return {detail::seed_series(num, p.num), detail::seed_series(den, p.den), same};
}

// The interval of a's ratio, or with b of a's minus b's. Paired: all four parts on the same
// frames, drawn together; else the numerators (on the same frames) and the denominators (on the
// same frames) drawn independently.
Interval gap_interval(const RatioParts& a, double ra, bool same_a, const RatioParts* b, double rb, bool same_b,
                      bool paired, const EvalOptions& o, std::uint64_t seed) {
  Influence in = influence(a, ra);
  if (b) {
    const Influence ib = influence(*b, rb);
    subtract(in.num, ib.num);
    subtract(in.den, ib.den);
  }
  const SeriesLayout nl = detail::frames_layout(a.num), dl = detail::frames_layout(a.den);
  if (paired) {
    for (std::size_t i = 0; i < in.num.size(); ++i) in.num[i] += in.den[i];
    const Resampler r = resampler(nl, in.num, o);
    const RatioSide sa = side(nl, nl, a, same_a);
    const RatioSide sb = b ? side(nl, nl, *b, same_b) : RatioSide{};
    return ratio_interval(r, nullptr, sa, b ? &sb : nullptr, o.bootstrap, seed);
  }
  const Resampler rn = resampler(nl, in.num, o), rd = resampler(dl, in.den, o);
  const RatioSide sa = side(nl, dl, a, false);
  const RatioSide sb = b ? side(nl, dl, *b, false) : RatioSide{};
  return ratio_interval(rn, &rd, sa, b ? &sb : nullptr, o.bootstrap, seed);
}

GapCell gap_cell(const DomainFrames& dom, const DomainFrames& ref, const EvalOptions& o, std::uint64_t seed) {
  GapCell c;
  c.seeds = static_cast<int>(dom.values.size());
  c.paired = covers(ref, dom);
  RatioParts p{dom, ref};
  if (c.paired) detail::keep_keys(p.den, dom.keys);
  c.frames = static_cast<std::int64_t>(p.num.keys.size());
  c.reference_frames = static_cast<std::int64_t>(p.den.keys.size());
  c.same_seeds = c.paired && dom.values.size() == ref.values.size();
  if (p.num.keys.empty() || p.den.keys.empty()) return c;
  c.ratio = ratio_of(p);
  if (std::isfinite(c.ratio) && o.bootstrap > 0)
    c.ci = gap_interval(p, c.ratio, c.same_seeds, nullptr, 0, false, c.paired, o, seed);
  return c;
}

// a's gap minus v's on the domain frames both scored (and, unpaired, the reference frames both
// scored).
GapDiff gap_diff(RatioParts a, RatioParts v, const EvalOptions& o, std::uint64_t seed) {
  GapDiff d;
  d.paired = covers(a.den, a.num) && covers(v.den, v.num);
  const auto dom = detail::common_keys(a.num.keys, v.num.keys);
  const auto ref = d.paired ? dom : detail::common_keys(a.den.keys, v.den.keys);
  for (RatioParts* p : {&a, &v}) {
    detail::keep_keys(p->num, dom);
    detail::keep_keys(p->den, ref);
  }
  d.frames = static_cast<std::int64_t>(dom.size());
  if (dom.empty() || ref.empty()) return d;
  const double ra = ratio_of(a), rv = ratio_of(v);
  d.value = ra - rv;
  if (!std::isfinite(d.value) || o.bootstrap <= 0) return d;
  const auto same = [&](const RatioParts& p) { return d.paired && p.num.values.size() == p.den.values.size(); };
  d.ci = gap_interval(a, ra, same(a), &v, rv, same(v), d.paired, o, seed);
  return d;
}

std::string joined(const std::set<std::string>& v) {
  std::string out;
  for (const auto& s : v) out += (out.empty() ? "" : ", ") + s;
  return out;
}

std::string gap_interval_note(const EvalOptions& o) {
  const std::string how = o.interval == IntervalMethod::kIid
                              ? "frames resampled one by one (iid; too narrow)"
                              : "blocks within sequences, sequences as clusters, seeds resampled first";
  return "95% intervals: " + how + "; paired domains: the same frames and seeds for both parts of the ratio, " +
         "unpaired: each part resampled on its own; " + std::to_string(o.bootstrap) + " resamples";
}

// The cells of every method on every domain but the reference.
void fill_gap_cells(const FramesOf& frames, const ScoredRuns& scored, GapTable& t, std::set<std::string>& domains) {
  std::uint64_t k = 0;
  for (const auto& m : t.methods) {
    const auto ref = frames.find({m, t.reference});
    if (ref == frames.end())
      throw UsageError("gap: method '" + m + "' has no run on the reference environment '" + t.reference + "'");
    for (const auto& [key, dom] : frames) {
      if (key.first != m || key.second == t.reference) continue;
      t.cells[key] = gap_cell(dom, ref->second, scored.opts, scored.opts.seed + 15485863 * ++k);
      domains.insert(key.second);
    }
  }
}

void fill_gap_diffs(const FramesOf& frames, const ScoredRuns& scored, GapTable& t) {
  std::uint64_t k = 0;
  const DomainFrames& vref = frames.at({t.vs, t.reference});
  for (const auto& m : t.methods) {
    if (m == t.vs) continue;
    const DomainFrames& mref = frames.at({m, t.reference});
    for (const auto& d : t.domains) {
      const auto a = frames.find({m, d}), v = frames.find({t.vs, d});
      ++k;
      if (a == frames.end() || v == frames.end()) continue;
      t.diffs[{m, d}] = gap_diff({a->second, mref}, {v->second, vref}, scored.opts, scored.opts.seed + 32452843 * k);
    }
  }
}

}  // namespace

GapTable gap_table(const ScoredRuns& scored, TableMetric metric, const std::string& reference, const std::string& vs) {
  GapTable t;
  t.metric = std::string(kTableMetrics.name(metric));
  t.reference = reference;
  const FramesOf frames = collect(scored, metric, t.methods);
  std::set<std::string> envs;
  for (const auto& [key, f] : frames) envs.insert(key.second);
  if (!envs.contains(reference))
    throw OptionError("reference", reference, "no run has this environment (the runs have " + joined(envs) + ")");
  if (!vs.empty() && std::find(t.methods.begin(), t.methods.end(), vs) == t.methods.end())
    throw OptionError("vs", vs,
                      "expected one of the runs' methods (" + joined({t.methods.begin(), t.methods.end()}) + ")");
  std::set<std::string> domains;
  fill_gap_cells(frames, scored, t, domains);
  if (domains.empty()) throw UsageError("gap: the runs have no test domain besides the reference '" + reference + "'");
  t.domains.assign(domains.begin(), domains.end());
  if (scored.opts.bootstrap > 0) t.interval = gap_interval_note(scored.opts);
  t.vs = vs;
  if (!vs.empty()) fill_gap_diffs(frames, scored, t);
  return t;
}

}  // namespace dgkit::metrics
