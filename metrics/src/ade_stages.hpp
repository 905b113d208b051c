#pragma once
// The stages of metrics::evaluate() (ade.cpp), exposed to the unit tests: place the predicted
// modes in the dataset, key the groups, score each frame's modes (ade_score.cpp), merge the
// per-chunk sums and aggregate per group (ade.cpp).
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "dgkit/core/dataset.hpp"
#include "dgkit/core/future.hpp"
#include "dgkit/core/runtime.hpp"
#include "dgkit/metrics/ade.hpp"
#include "dgkit/metrics/predictions.hpp"

namespace dgkit::metrics::detail {

using dgkit::advise_huge_pages;  // core/runtime.hpp
using dgkit::reserve_large;

// One predicted mode, placed in the dataset.
struct Entry {
  std::uint32_t seq;   // index into Dataset::sequences
  std::int64_t frame;  // frame index in it
  const PredictionSample* s;
};

// Every predicted mode, sorted by (sequence, frame) with the file order kept within a frame;
// the modes of predicted frame f are entries[starts[f], starts[f + 1]).
struct Placed {
  std::vector<Entry> entries;
  std::vector<std::size_t> starts;  // frames() + 1 values, the last entries.size()
  std::size_t frames() const { return starts.size() - 1; }
};

// Throws DataError(preds.file, line) for a sequence not in the dataset, a frame out of range
// or a prediction without points.
Placed place_predictions(const Dataset& ds, const Predictions& preds);

// Group keys and the group of each sequence: sorted environments or sequence names, the turn
// classes (kTurnClasses order; of_sequence unused), the tags' labels (by tag: of_frame; both
// moved out of tags), or one group "" without grouping.
struct Groups {
  std::vector<std::string> keys;
  std::vector<std::uint32_t> of_sequence;            // one per Dataset::sequences
  std::vector<std::vector<std::uint32_t>> of_frame;  // by tag: [sequence][frame]
};
Groups make_groups(const Dataset& ds, GroupBy by, FrameTags* tags = nullptr);

// The query time t matches (qt = grid_times: k * horizon / points for k = first_k, first_k + 1,
// ...): the index into qt of the nearest k when within tolerance_s, else -1.
int match_query_time(double t, const std::vector<double>& qt, double horizon_s, double tolerance_s, int first_k = 1);

// match_query_time under the options, remembered at the query times themselves: the n-th point
// of a mode at exactly qt[n], the usual case, costs one comparison.
class QueryMatcher {
 public:
  QueryMatcher(const std::vector<double>& qt, const EvalOptions& o);
  // The match of a mode's point at time t, its position-th.
  int operator()(double t, std::size_t position) const {
    return position < qt_.size() && t == qt_[position] ? at_qt_[position] : match(t);
  }
  int match(double t) const { return match_query_time(t, qt_, horizon_s_, tolerance_s_, first_k_); }
  // When s's points are exactly at the first query times, their matches into qi.
  bool on_grid(const PredictionSample& s, std::vector<int>& qi) const;

 private:
  std::vector<double> qt_;
  std::vector<int> at_qt_;
  bool matches_itself_ = false;  // every query time matches one
  double horizon_s_, tolerance_s_;
  int first_k_;
};

// The predictions as the paper grid scores them: points at t = horizon (± tolerance) removed
// (counted in off_grid), a point (0, 0) at t = 0 added to every mode without one, points in
// time order.
Predictions on_paper_grid(const Predictions& preds, const EvalOptions& o, std::int64_t& off_grid);

// The frame rate (Hz) of each sequence: (frames - 1) / duration; 1 for a sequence of one frame.
std::vector<double> sequence_rates(const Dataset& ds);

// Errors of one mode against the frame's future at the query times qi (one per point of s).
struct ModeErrors {
  bool usable = false;  // has a valid final point (mask valid) or any valid point (l5kit)
  double ade = 0, fde = 0, maxerr = 0, lon = 0, lat = 0, dx = 0, dy = 0;
};
// With point_err, each valid point's L2 error into point_err[k] (k: the point's index in s).
ModeErrors mode_errors(const PredictionSample& s, const std::vector<int>& qi, const std::vector<FuturePoint>& gt,
                       Mask mask, double* point_err = nullptr);

// What became of a predicted frame.
enum class FrameStatus : std::uint8_t { kScored, kFutureIncomplete, kNoValidFuture, kNoQueryTime };

struct FrameScore {
  FrameStatus status = FrameStatus::kScored;
  const PredictionSample* best = nullptr;  // the most probable mode (more_probable)
  std::vector<int> best_qi;                // its points' query-time indices (when scored)
  std::vector<double> best_err;            // its valid points' L2 errors (when scored)
  const PredictionPoint* bad = nullptr;    // kNoQueryTime: the first point matching no query time
};

// Scores the modes [first, last) of one frame against its future gt: the single-mode figures of
// the most probable mode and the multi-modal ones over all, into r (sequence, group and index
// are the caller's).
FrameScore score_frame(const Entry* first, const Entry* last, const std::vector<FuturePoint>& gt,
                       const std::vector<double>& qt, const EvalOptions& o, SampleResult& r);
// The same into the caller's fs, with qi as scratch: no allocation per frame once their buffers
// have grown.
void score_frame(const Entry* first, const Entry* last, const std::vector<FuturePoint>& gt, const QueryMatcher& match,
                 const EvalOptions& o, SampleResult& r, FrameScore& fs, std::vector<int>& qi);

// A run of consecutive predicted frames, scored independently of the others.
struct Chunk {
  std::size_t begin = 0, end = 0;  // [begin, end) of the predicted frames
  std::vector<double> h_sum;       // groups x query times: error against horizon sums
  std::vector<std::int64_t> h_n;
  std::int64_t error_line = -1;  // the first point of the chunk matching no query time
  std::string error;
};

// Chunks of at most `size` frames covering [0, frames).
std::vector<Chunk> make_chunks(std::size_t frames, std::size_t size);

// What scoring reads: the dataset, the placed modes, their groups, the query times.
struct Scoring {
  const Dataset& ds;
  const Placed& placed;
  const Groups& groups;
  const std::vector<double>& qt;
  const QueryMatcher& match;
  const EvalOptions& opts;
};

// Scores the frames of ch into results/status (slots by frame), the horizon sums into ch; stops
// at the first point matching no query time (ch.error_line, ch.error). The futures come from a
// FutureSampler per run of frames of one sequence in the chunk, prepared for that run only.
void score_chunk(const Scoring& s, Chunk& ch, std::vector<SampleResult>& results, std::vector<FrameStatus>& status);

// The message of a point at time t that matches no query time.
std::string no_query_time_message(double t, const EvalOptions& o);

// A group's samples and sums, aggregated by finish().
struct Accum {
  std::vector<const SampleResult*> samples;
  std::map<std::string, std::int64_t> skipped;
  std::int64_t k = 0;
  std::vector<double> h_sum;
  std::vector<std::int64_t> h_n;
};

// Every group's accumulator and the whole's, with the chunks' horizon sums added in order.
struct Merged {
  Accum all;
  std::vector<Accum> groups;
};
Merged merge_horizons(const std::vector<Chunk>& chunks, std::size_t groups, std::size_t query_times);

// Counts the frames not scored by reason (per group and in all), and keeps the scored results
// only, in order.
void keep_scored(std::vector<SampleResult>& results, const std::vector<FrameStatus>& status, Merged& m);

// Adds the samples (which must outlive m) to all and, with groups, to their group, with the
// largest k.
void add_samples(const std::vector<SampleResult>& samples, Merged& m, bool groups = true);

// The samples (in dataset order) as time series of their sequences, at rate_hz[sequence].
SeriesLayout layout_of(const std::vector<const SampleResult*>& samples, const std::vector<double>& rate_hz);

// Bootstrap 95 % intervals of ade, fde, minade and minfde from o.bootstrap draws of a.samples
// under o's interval method and block rule (blocks sized on the ADE series).
void bootstrap_intervals(const Accum& a, const EvalOptions& o, std::uint64_t seed, const std::vector<double>& rate_hz,
                         Metrics& m);

// The figures of one group (means over its samples, horizon curve, intervals).
Metrics finish(const Accum& a, const std::vector<double>& qt, const EvalOptions& o, std::uint64_t seed,
               const std::vector<double>& rate_hz);

}  // namespace dgkit::metrics::detail
