#include "dgkit/metrics/ade.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>

#include <tbb/parallel_for.h>

#include "ade_stages.hpp"
#include "dgkit/core/error.hpp"
#include "dgkit/core/text.hpp"

namespace dgkit::metrics {

bool parse_group_by(const std::string& s, GroupBy& out) {
  if (s.empty()) {
    out = GroupBy::kNone;
    return true;
  }
  return kGroupBys.parse(s, out);
}

std::string to_string(GroupBy g) { return std::string(kGroupBys.name(g)); }
bool parse_mask(const std::string& s, Mask& out) { return kMasks.parse(s, out); }
std::string to_string(Mask m) { return std::string(kMasks.name(m)); }
std::string to_string(MinAde m) { return std::string(kMinAdes.name(m)); }
std::string to_string(Miss m) { return std::string(kMisses.name(m)); }
std::string to_string(Grid g) { return std::string(kGrids.name(g)); }

std::vector<double> grid_times(const FutureOptions& future, Grid grid) {
  std::vector<double> qt = query_times(future);
  if (grid == Grid::kPaper)
    for (std::size_t k = 0; k < qt.size(); ++k)
      qt[k] = future.horizon_s * static_cast<double>(k) / static_cast<double>(qt.size());
  return qt;
}

ReadOptions metrics_read_options() {
  ReadOptions ro;
  ro.verify_checksums = false;
  ro.check_images = false;
  return ro;
}

std::string EvalOptions::check() const {
  if (std::string e = future.check(); !e.empty()) return e;
  const auto bad = [](const char* field, double v, const char* rule) {
    return std::string(field) + " = " + text::format_double(v) + ": " + rule;
  };
  if (!(t_tolerance_s > 0.0) || !std::isfinite(t_tolerance_s))
    return bad("t_tolerance_s", t_tolerance_s, "expected a positive number of seconds");
  if (!(miss_threshold_m > 0.0) || !std::isfinite(miss_threshold_m))
    return bad("miss_threshold_m", miss_threshold_m, "expected a positive distance in metres");
  if (!(turn_threshold_rad > 0.0) || !std::isfinite(turn_threshold_rad))
    return bad("turn_threshold_rad", turn_threshold_rad, "expected a positive angle");
  if (bootstrap < 0 || bootstrap > 100000)
    return "bootstrap = " + std::to_string(bootstrap) + ": expected 0..100000 resamples";
  if (!(block_s >= 0.0) || !std::isfinite(block_s))
    return bad("block_s", block_s, "expected a block length in seconds (0: automatic)");
  if (interval == IntervalMethod::kIid && block_s > 0.0)
    return bad("block_s", block_s, "needs interval = block (iid draws single frames)");
  if (by == GroupBy::kTag && !tags) return "by = tag: needs the frames' tags (tags files)";
  if (by != GroupBy::kTag && tags) return "tags = " + std::to_string(tags->files.size()) + " files: need by = tag";
  return {};
}

namespace detail {

namespace {

void zero_horizon(Accum& a, std::size_t query_times) {
  a.h_sum.assign(query_times, 0.0);
  a.h_n.assign(query_times, 0);
}

// Counts, k and the horizon curve of a group (defined with or without samples).
void set_counts(Metrics& m, const Accum& a, const std::vector<double>& qt) {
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
}

// The means over the samples, summed in sample order in one pass over them.
void set_means(Metrics& m, const Accum& a) {
  double ade = 0, fde = 0, lon = 0, lat = 0, dx = 0, dy = 0, minade = 0, minfde = 0, brier = 0;
  std::int64_t misses = 0;
  for (const SampleResult* r : a.samples) {
    ade += r->ade;
    fde += r->fde;
    lon += r->lon;
    lat += r->lat;
    dx += r->dx;
    dy += r->dy;
    minade += r->minade;
    minfde += r->minfde;
    brier += r->brier;
    misses += r->miss ? 1 : 0;
  }
  const auto n = static_cast<double>(a.samples.size());
  m.ade = ade / n;
  m.fde = fde / n;
  m.long_err = lon / n;
  m.lat_err = lat / n;
  m.dx_err = dx / n;
  m.dy_err = dy / n;
  m.minade = minade / n;
  m.minfde = minfde / n;
  m.brier_minfde = brier / n;
  m.miss_rate = static_cast<double>(misses) / n;
}

}  // namespace

Merged merge_horizons(const std::vector<Chunk>& chunks, std::size_t groups, std::size_t query_times) {
  Merged m;
  m.groups.resize(groups);
  zero_horizon(m.all, query_times);
  for (auto& a : m.groups) zero_horizon(a, query_times);
  for (const auto& ch : chunks)
    for (std::size_t g = 0; g < groups; ++g)
      for (std::size_t q = 0; q < query_times; ++q) {
        const double sum = ch.h_sum[g * query_times + q];
        const std::int64_t n = ch.h_n[g * query_times + q];
        m.groups[g].h_sum[q] += sum;
        m.groups[g].h_n[q] += n;
        m.all.h_sum[q] += sum;
        m.all.h_n[q] += n;
      }
  return m;
}

void keep_scored(std::vector<SampleResult>& results, const std::vector<FrameStatus>& status, Merged& m) {
  std::size_t scored = 0;
  for (std::size_t f = 0; f < results.size(); ++f) {
    if (status[f] != FrameStatus::kScored) {
      const std::string why(kSkipReasons.name(
          status[f] == FrameStatus::kFutureIncomplete ? SkipReason::kFutureIncomplete : SkipReason::kNoValidFuture));
      ++m.all.skipped[why];
      ++m.groups[results[f].group].skipped[why];
      continue;
    }
    if (scored != f) results[scored] = results[f];
    ++scored;
  }
  results.resize(scored);
}

void add_samples(const std::vector<SampleResult>& samples, Merged& m, bool groups) {
  reserve_large(m.all.samples, m.all.samples.size() + samples.size());
  for (const auto& r : samples) {
    m.all.samples.push_back(&r);
    m.all.k = std::max(m.all.k, r.modes);
  }
  if (!groups) return;
  std::vector<std::size_t> n(m.groups.size(), 0);
  for (const auto& r : samples) ++n[r.group];
  for (std::size_t g = 0; g < n.size(); ++g) reserve_large(m.groups[g].samples, m.groups[g].samples.size() + n[g]);
  for (const auto& r : samples) {
    Accum& g = m.groups[r.group];
    g.samples.push_back(&r);
    g.k = std::max(g.k, r.modes);
  }
}

SeriesLayout layout_of(const std::vector<const SampleResult*>& samples, const std::vector<double>& rate_hz) {
  SeriesLayout l;
  std::size_t run = 0;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    ++run;
    if (i + 1 == samples.size() || samples[i + 1]->sequence != samples[i]->sequence) {
      l.add(run, rate_hz.at(samples[i]->sequence));
      run = 0;
    }
  }
  return l;
}

void bootstrap_intervals(const Accum& a, const EvalOptions& o, std::uint64_t seed, const std::vector<double>& rate_hz,
                         Metrics& m) {
  if (a.samples.empty() || o.bootstrap <= 0) return;
  SeriesLayout layout = layout_of(a.samples, rate_hz);
  const auto series = [&](double SampleResult::*field) {
    std::vector<double> v;
    v.reserve(a.samples.size());
    for (const auto* r : a.samples) v.push_back(r->*field);
    return v;
  };
  const std::vector<double> ade = series(&SampleResult::ade);
  std::vector<std::size_t> block = block_lengths(layout, ade, o.block_rule());
  std::vector<SeriesSums> figures{SeriesSums(layout, ade), SeriesSums(layout, series(&SampleResult::fde)),
                                  SeriesSums(layout, series(&SampleResult::minade)),
                                  SeriesSums(layout, series(&SampleResult::minfde))};
  const Resampler r(std::move(layout), std::move(block), o.interval);
  const std::vector<Interval> ci = mean_intervals(r, figures, o.bootstrap, seed);
  m.ade_ci = ci[0];
  m.fde_ci = ci[1];
  m.minade_ci = ci[2];
  m.minfde_ci = ci[3];
  m.ci_block_s = r.mean_block_s();
}

Metrics finish(const Accum& a, const std::vector<double>& qt, const EvalOptions& o, std::uint64_t seed,
               const std::vector<double>& rate_hz) {
  Metrics m;
  set_counts(m, a, qt);
  if (a.samples.empty()) return m;
  set_means(m, a);
  bootstrap_intervals(a, o, seed, rate_hz, m);
  return m;
}

}  // namespace detail

namespace {

using namespace detail;

// Scores every predicted frame in parallel chunks; results land in fixed slots (by frame). Throws
// the first point matching no query time, in dataset order.
std::vector<Chunk> score_frames(const Dataset& ds, const Predictions& preds, const Placed& placed, const Groups& groups,
                                const std::vector<double>& qt, const EvalOptions& opts,
                                std::vector<SampleResult>& results, std::vector<FrameStatus>& status) {
  reserve_large(results, placed.frames());
  results.assign(placed.frames(), {});
  status.assign(placed.frames(), FrameStatus::kScored);
  std::vector<Chunk> chunks = make_chunks(placed.frames(), 2048);
  const QueryMatcher match(qt, opts);
  const Scoring scoring{ds, placed, groups, qt, match, opts};
  tbb::parallel_for(std::size_t{0}, chunks.size(),
                    [&](std::size_t ci) { score_chunk(scoring, chunks[ci], results, status); });
  for (const auto& ch : chunks)
    if (ch.error_line >= 0) throw DataError(preds.file, ch.error_line, ch.error);
  return chunks;
}

// The figures of all and, when grouping, of each group somebody predicted (own derived seeds).
void finish_report(EvalReport& rep, const Merged& m, const std::vector<double>& qt, const EvalOptions& opts) {
  rep.all = finish(m.all, qt, opts, opts.seed, rep.rate_hz);
  if (opts.by == GroupBy::kNone) return;
  std::uint64_t g_seed = opts.seed;
  for (std::size_t g = 0; g < m.groups.size(); ++g) {
    ++g_seed;
    if (m.groups[g].samples.empty() && m.groups[g].skipped.empty()) continue;  // a group nobody predicted
    rep.groups[rep.group_keys[g]] = finish(m.groups[g], qt, opts, g_seed, rep.rate_hz);
  }
}

std::int64_t frames_of(const Dataset& ds) {
  std::size_t frames = 0;
  for (const auto& seq : ds.sequences) frames += seq.frames.size();
  return static_cast<std::int64_t>(frames);
}

}  // namespace

EvalReport evaluate(const Dataset& ds, const Predictions& preds_in, const EvalOptions& opts) {
  throw_if_invalid(opts.check());
  const std::vector<double> qt = grid_times(opts.future, opts.grid);
  std::int64_t off_grid = 0;
  Predictions on_grid;
  if (opts.grid == Grid::kPaper) on_grid = on_paper_grid(preds_in, opts, off_grid);
  const Predictions& preds = opts.grid == Grid::kPaper ? on_grid : preds_in;
  const Placed placed = place_predictions(ds, preds);
  FrameTags tags;
  if (opts.by == GroupBy::kTag) tags = join_tags(*opts.tags, ds, opts.tags_by_env);
  Groups groups = make_groups(ds, opts.by, &tags);
  std::vector<SampleResult> results;
  std::vector<FrameStatus> status;
  const std::vector<Chunk> chunks = score_frames(ds, preds, placed, groups, qt, opts, results, status);

  EvalReport rep;
  rep.by = opts.by;
  rep.grid = opts.grid;
  rep.interval = opts.interval;
  rep.rate_hz = sequence_rates(ds);
  rep.points_off_grid = off_grid;
  rep.tags = std::move(tags.summary);
  rep.group_keys = std::move(groups.keys);
  Merged merged = merge_horizons(chunks, rep.group_keys.size(), qt.size());
  keep_scored(results, status, merged);
  rep.samples = std::move(results);
  add_samples(rep.samples, merged, opts.by != GroupBy::kNone);  // without grouping only all is reported
  finish_report(rep, merged, qt, opts);
  rep.frames_without_prediction = frames_of(ds) - static_cast<std::int64_t>(placed.frames());
  return rep;
}

}  // namespace dgkit::metrics
