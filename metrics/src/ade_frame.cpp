// Per-frame scoring of evaluate() (ade_stages.hpp): matching the points to query times, the
// errors of each mode and of each frame, a chunk of frames against their sampled futures.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <optional>

#include "ade_stages.hpp"

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace dgkit::metrics::detail {

namespace {

// Multi-modal figures over the usable modes of a frame.
struct ModeTotals {
  bool best_usable = false;
  double min_ade = INFINITY, minfde = INFINITY, minmax = INFINITY, prob_at_minfde = 0, ade_at_minfde = 0;
  void add(const ModeErrors& e, double prob) {
    min_ade = std::min(min_ade, e.ade);
    if (e.fde < minfde) {
      minfde = e.fde;
      prob_at_minfde = prob;
      ade_at_minfde = e.ade;
    }
    minmax = std::min(minmax, e.maxerr);
  }
};

// The query-time index of every point of s into qi; false with bad at the first that has none.
bool match_points(const PredictionSample& s, const QueryMatcher& match, std::vector<int>& qi,
                  const PredictionPoint*& bad) {
  if (match.on_grid(s, qi)) return true;
  qi.resize(s.points.size());
  for (std::size_t k = 0; k < s.points.size(); ++k) {
    qi[k] = match(s.points[k].t, k);
    if (qi[k] < 0) {
      bad = &s.points[k];
      return false;
    }
  }
  return true;
}

void set_single_mode(SampleResult& r, const ModeErrors& e) {
  r.ade = e.ade;
  r.fde = e.fde;
  r.lon = e.lon;
  r.lat = e.lat;
  r.dx = e.dx;
  r.dy = e.dy;
}

void set_multi_mode(SampleResult& r, const ModeTotals& t, const EvalOptions& o) {
  r.minfde = t.minfde;
  r.minade = o.minade == MinAde::kArgoverse ? t.ade_at_minfde : t.min_ade;
  r.brier = t.minfde + (1.0 - t.prob_at_minfde) * (1.0 - t.prob_at_minfde);
  r.miss = (o.miss == Miss::kFde ? t.minfde : t.minmax) > o.miss_threshold_m;
}

// The most probable mode's point errors into the chunk's horizon sums of its group.
void add_horizon(Chunk& ch, std::size_t group, std::size_t nq, const FrameScore& fs,
                 const std::vector<FuturePoint>& gt) {
  for (std::size_t k = 0; k < fs.best_qi.size(); ++k) {
    const auto q = static_cast<std::size_t>(fs.best_qi[k]);
    if (!gt[q].valid) continue;
    ch.h_sum[group * nq + q] += fs.best_err[k];
    ++ch.h_n[group * nq + q];
  }
}

// A sampler prepares every frame of its stretch: predicted frames further apart than this start
// a new one, so that sparse predictions do not prepare the frames between them.
constexpr std::int64_t kMaxFramesBetween = 32;

// The frame of the last predicted frame before end in a run from predicted frame f: in its
// sequence, each at most kMaxFramesBetween frames after the one before.
std::size_t last_frame_of_run(const Placed& placed, std::size_t f, std::size_t end) {
  const auto at = [&](std::size_t g) -> const Entry& { return placed.entries[placed.starts[g]]; };
  while (f + 1 < end && at(f + 1).seq == at(f).seq && at(f + 1).frame - at(f).frame <= kMaxFramesBetween) ++f;
  return static_cast<std::size_t>(at(f).frame);
}

std::uint32_t turn_group(const std::vector<FuturePoint>& gt, double threshold_rad) {
  TurnClass tc = TurnClass::kUnknown;
  kTurnClasses.parse(turn_class(gt, threshold_rad), tc);
  return static_cast<std::uint32_t>(tc);
}

}  // namespace

ModeErrors mode_errors(const PredictionSample& s, const std::vector<int>& qi, const std::vector<FuturePoint>& gt,
                       Mask mask, double* point_err) {
  ModeErrors m;
  int valid = 0;
#if defined(__SSE2__)
  // (x, y) of a point and (cos_yaw, sin_yaw) of a future point are adjacent: one SSE2 register
  // each, two lanes summed in point order as the scalar code below sums them.
  static_assert(offsetof(PredictionPoint, y) == offsetof(PredictionPoint, x) + sizeof(double));
  static_assert(offsetof(FuturePoint, y) == offsetof(FuturePoint, x) + sizeof(double));
  static_assert(offsetof(FuturePoint, sin_yaw) == offsetof(FuturePoint, cos_yaw) + sizeof(double));
  const __m128d sign = _mm_set1_pd(-0.0), sign_lo = _mm_set_sd(-0.0);
  __m128d dxy = _mm_setzero_pd(), lonlat = _mm_setzero_pd();  // sums of |ex|, |ey| and of |lon|, |lat|
  for (std::size_t k = 0; k < qi.size(); ++k) {
    const FuturePoint& g = gt[static_cast<std::size_t>(qi[k])];
    if (!g.valid) continue;
    const __m128d d = _mm_sub_pd(_mm_loadu_pd(&s.points[k].x), _mm_loadu_pd(&g.x));  // (ex, ey)
    const __m128d cs = _mm_loadu_pd(&g.cos_yaw);
    const __m128d sq = _mm_mul_pd(d, d);
    const __m128d p1 = _mm_mul_pd(cs, d);                                              // (c ex, s ey)
    const __m128d p2 = _mm_mul_pd(_mm_xor_pd(_mm_shuffle_pd(cs, cs, 1), sign_lo), d);  // (-s ex, c ey)
    const auto sum = [](__m128d v) { return _mm_add_sd(v, _mm_unpackhi_pd(v, v)); };   // lo + hi
    const double e = _mm_cvtsd_f64(_mm_sqrt_sd(sq, sum(sq)));
    lonlat = _mm_add_pd(lonlat, _mm_andnot_pd(sign, _mm_unpacklo_pd(sum(p1), sum(p2))));
    dxy = _mm_add_pd(dxy, _mm_andnot_pd(sign, d));
    if (point_err) point_err[k] = e;
    m.ade += e;
    m.maxerr = std::max(m.maxerr, e);
    ++valid;
  }
  alignas(16) double v[2];
  _mm_store_pd(v, lonlat);
  m.lon = v[0], m.lat = v[1];
  _mm_store_pd(v, dxy);
  m.dx = v[0], m.dy = v[1];
#else
  for (std::size_t k = 0; k < qi.size(); ++k) {
    const FuturePoint& g = gt[static_cast<std::size_t>(qi[k])];
    if (!g.valid) continue;
    const double ex = s.points[k].x - g.x, ey = s.points[k].y - g.y;
    const double e = std::sqrt(ex * ex + ey * ey);
    if (point_err) point_err[k] = e;
    m.ade += e;
    m.lon += std::abs(g.cos_yaw * ex + g.sin_yaw * ey);  // split_along_heading(ex, ey, g.yaw)
    m.lat += std::abs(-g.sin_yaw * ex + g.cos_yaw * ey);
    m.dx += std::abs(ex);
    m.dy += std::abs(ey);
    m.maxerr = std::max(m.maxerr, e);
    ++valid;
  }
#endif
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

QueryMatcher::QueryMatcher(const std::vector<double>& qt, const EvalOptions& o)
    : qt_(qt), horizon_s_(o.future.horizon_s), tolerance_s_(o.t_tolerance_s), first_k_(o.grid == Grid::kPaper ? 0 : 1) {
  at_qt_.reserve(qt_.size());
  for (double t : qt_) at_qt_.push_back(match(t));
  matches_itself_ = std::find(at_qt_.begin(), at_qt_.end(), -1) == at_qt_.end();
}

bool QueryMatcher::on_grid(const PredictionSample& s, std::vector<int>& qi) const {
  const std::size_t n = s.points.size();
  if (!matches_itself_ || n > qt_.size()) return false;
  for (std::size_t k = 0; k < n; ++k)
    if (!(s.points[k].t == qt_[k])) return false;
  qi.assign(at_qt_.begin(), at_qt_.begin() + static_cast<std::ptrdiff_t>(n));
  return true;
}

FrameScore score_frame(const Entry* first, const Entry* last, const std::vector<FuturePoint>& gt,
                       const std::vector<double>& qt, const EvalOptions& o, SampleResult& r) {
  FrameScore fs;
  std::vector<int> qi;
  score_frame(first, last, gt, QueryMatcher(qt, o), o, r, fs, qi);
  return fs;
}

void score_frame(const Entry* first, const Entry* last, const std::vector<FuturePoint>& gt, const QueryMatcher& match,
                 const EvalOptions& o, SampleResult& r, FrameScore& fs, std::vector<int>& qi) {
  fs.status = FrameStatus::kScored;
  fs.bad = nullptr;
  fs.best_qi.clear();
  fs.best = first->s;
  for (const Entry* m = first; m != last; ++m)
    if (more_probable(*m->s, *fs.best)) fs.best = m->s;
  fs.best_err.resize(fs.best->points.size());
  r.modes = last - first;
  ModeTotals t;
  for (const Entry* m = first; m != last; ++m) {
    if (!match_points(*m->s, match, qi, fs.bad)) {
      fs.status = FrameStatus::kNoQueryTime;
      return;
    }
    const ModeErrors e = mode_errors(*m->s, qi, gt, o.mask, m->s == fs.best ? fs.best_err.data() : nullptr);
    if (!e.usable) continue;
    if (m->s == fs.best) {
      t.best_usable = true;
      set_single_mode(r, e);
      fs.best_qi = qi;
    }
    t.add(e, m->s->prob);
  }
  if (!t.best_usable) {
    fs.status = o.mask == Mask::kValid ? FrameStatus::kFutureIncomplete : FrameStatus::kNoValidFuture;
    return;
  }
  set_multi_mode(r, t, o);
}

namespace {

// The scoring of one chunk: a future sampler per run of frames of one sequence, the futures of
// up to kRun consecutive frames at a time, the scratch buffers of score_frame.
class ChunkScorer {
 public:
  static constexpr std::size_t kRun = 8;
  ChunkScorer(const Scoring& s, Chunk& ch)
      : s_(s), ch_(ch), turn_(s.opts.by == GroupBy::kTurn), tag_(s.opts.by == GroupBy::kTag) {}

  // The futures of the predicted frames f, f + 1, ..., f + n - 1 (consecutive frames of one
  // sequence, n <= kRun); returns n and sets their results' sequence, index and group.
  std::size_t sample_run(std::size_t f, std::vector<SampleResult>& results) {
    const Entry& e = entry(f);
    if (!sampler_ || e.seq != sampler_seq_ || e.frame > sampler_last_) {
      sampler_last_ = static_cast<std::int64_t>(last_frame_of_run(s_.placed, f, ch_.end));
      sampler_.emplace(s_.ds.sequences[e.seq], s_.opts.future.max_gap_s, static_cast<std::size_t>(e.frame),
                       static_cast<std::size_t>(sampler_last_) + 1, s_.opts.future.horizon_s);
      sampler_seq_ = e.seq;
    }
    std::size_t n = 1;
    while (n < kRun && f + n < ch_.end && entry(f + n).seq == e.seq &&
           entry(f + n).frame == e.frame + static_cast<std::int64_t>(n))
      ++n;
    const auto i = static_cast<std::size_t>(e.frame);
    if (turn_)
      for (std::size_t m = 0; m < n; ++m) sampler_->sample(i + m, s_.qt, gt_[m]);
    else
      sampler_->sample_without_yaw(i, n, s_.qt, gt_);
    for (std::size_t m = 0; m < n; ++m) {
      SampleResult& r = results[f + m];
      r.sequence = e.seq;
      r.index = e.frame + static_cast<std::int64_t>(m);
      r.group = turn_  ? turn_group(gt_[m], s_.opts.turn_threshold_rad)
                : tag_ ? s_.groups.of_frame[e.seq][static_cast<std::size_t>(r.index)]
                       : s_.groups.of_sequence[e.seq];
    }
    return n;
  }

  // Scores predicted frame f against the m-th future of its run into r, the horizon sums into the
  // chunk; the first point matching no query time into its error.
  FrameStatus score(std::size_t f, std::size_t m, SampleResult& r) {
    const Entry* first = &s_.placed.entries[s_.placed.starts[f]];
    const Entry* last = &s_.placed.entries[s_.placed.starts[f + 1]];
    score_frame(first, last, gt_[m], s_.match, s_.opts, r, fs_, qi_);
    if (fs_.status == FrameStatus::kNoQueryTime) {
      ch_.error_line = fs_.bad->line;
      ch_.error = no_query_time_message(fs_.bad->t, s_.opts);
    }
    if (fs_.status == FrameStatus::kScored) add_horizon(ch_, r.group, s_.qt.size(), fs_, gt_[m]);
    return fs_.status;
  }

 private:
  const Entry& entry(std::size_t f) const { return s_.placed.entries[s_.placed.starts[f]]; }

  const Scoring& s_;
  Chunk& ch_;
  const bool turn_;  // --by turn: the only reader of the futures' yaw
  const bool tag_;   // --by tag: a group per frame
  std::optional<FutureSampler> sampler_;
  std::uint32_t sampler_seq_ = 0;
  std::int64_t sampler_last_ = 0;  // the last predicted frame it was prepared for
  std::vector<FuturePoint> gt_[kRun];
  std::vector<int> qi_;
  FrameScore fs_;
};

}  // namespace

void score_chunk(const Scoring& s, Chunk& ch, std::vector<SampleResult>& results, std::vector<FrameStatus>& status) {
  const std::size_t nq = s.qt.size();
  ch.h_sum.assign(s.groups.keys.size() * nq, 0.0);
  ch.h_n.assign(s.groups.keys.size() * nq, 0);
  ChunkScorer scorer(s, ch);
  for (std::size_t f = ch.begin; f < ch.end;) {
    const std::size_t n = scorer.sample_run(f, results);
    for (std::size_t m = 0; m < n; ++m, ++f) {
      status[f] = scorer.score(f, m, results[f]);
      if (status[f] == FrameStatus::kNoQueryTime) return;
    }
  }
}

}  // namespace dgkit::metrics::detail
