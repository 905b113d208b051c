#pragma once
// Bootstrap intervals for per-frame figures of driving sequences (docs/dgeval.md, "Intervals").
// Consecutive frames share most of their future, so their errors are strongly correlated
// (autocorrelation about 0.97 frame to frame): resampling frames one by one makes intervals
// about 3x too narrow. The default resamples, within each sequence, contiguous circular blocks
// (Politis & Romano 1992) at least one horizon long, and, where a group holds several
// sequences, the sequences themselves as clusters. The i.i.d. frame bootstrap stays available
// by name. Seeds of a method are a level above: a draw resamples the seeds, then the blocks.
#include <cstddef>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include "dgkit/core/enum_table.hpp"

namespace dgkit::metrics {

struct Interval {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  double lo = kNaN, hi = kNaN;
};

// The 2.5 and 97.5 percentiles of values (linear interpolation between order statistics); NaN
// when empty.
Interval percentile_interval(std::vector<double> values);

enum class IntervalMethod {
  kBlock,  // circular blocks within sequences, sequences as clusters (the default)
  kIid,    // frames one by one, as if independent (too narrow on driving data)
};
inline constexpr auto kIntervalMethods =
    make_enum_table<IntervalMethod>({{IntervalMethod::kBlock, "block"}, {IntervalMethod::kIid, "iid"}});

// How blocks are sized.
struct BlockRule {
  IntervalMethod method = IntervalMethod::kBlock;
  double block_s = 0.0;    // > 0: every block this long; 0: automatic (below)
  double horizon_s = 3.0;  // automatic: at least the horizon, longer where politis_white_block says so
};

// The frames of one group as time series: sequence s holds the frames [starts[s], starts[s + 1])
// of the flat per-frame arrays, in time order, at rate_hz[s] frames per second.
struct SeriesLayout {
  std::vector<std::size_t> starts{0};
  std::vector<double> rate_hz;
  std::size_t sequences() const { return rate_hz.size(); }
  std::size_t frames() const { return starts.back(); }
  std::size_t length(std::size_t s) const { return starts[s + 1] - starts[s]; }
  // Appends a sequence of n frames.
  void add(std::size_t n, double rate);
};

// Politis & White (2004) automatic block length (frames) for the circular block bootstrap of the
// mean of x, with the correction of Patton, Politis & White (2009): (2 G^2 / D)^(1/3) n^(1/3)
// from flat-top lag-window estimates, at most min(3 sqrt(n), n / 3). 1 for a constant series
// or fewer than 8 values.
double politis_white_block(const double* x, std::size_t n);

// The block length (frames) of each sequence of the layout under rule, for the per-frame values
// (flat, layout order; the automatic rule reads their autocorrelation): block_s or the larger
// of the horizon and politis_white_block, both in frames at the sequence's rate; a sequence
// shorter than three blocks gets blocks of a third of its length (at least 1).
std::vector<std::size_t> block_lengths(const SeriesLayout& layout, const std::vector<double>& values,
                                       const BlockRule& rule);

// A contiguous run of frames of one sequence, wrapping from its end to its start.
struct Segment {
  std::uint32_t seq = 0;
  std::uint32_t start = 0;  // frame within the sequence
  std::uint32_t len = 0;
};

// Draws resamples of a layout's frames as segments.
class Resampler {
 public:
  // block: one length per sequence (block_lengths; ignored by kIid).
  Resampler(SeriesLayout layout, std::vector<std::size_t> block, IntervalMethod method);
  // kBlock: the sequences drawn with replacement when there are several (else the one), then
  // ceil(n / L) blocks at uniform starts in each, the last cut so that it contributes its n
  // frames. kIid: frames() frames drawn uniformly from all, one segment each.
  void draw(std::mt19937_64& rng, std::vector<Segment>& out) const;
  const SeriesLayout& layout() const { return layout_; }
  const std::vector<std::size_t>& block() const { return block_; }
  IntervalMethod method() const { return method_; }
  // The mean block length in seconds, weighted by frames (NaN for kIid or no frames).
  double mean_block_s() const;

 private:
  SeriesLayout layout_;
  std::vector<std::size_t> block_;
  IntervalMethod method_;
};

// Prefix sums of per-frame values (flat, layout order; values.size() == layout.frames()): the
// sum over a resample in one subtraction per segment.
class SeriesSums {
 public:
  SeriesSums(const SeriesLayout& layout, const std::vector<double>& values);
  double sum(const std::vector<Segment>& segments) const;

 private:
  std::vector<std::size_t> starts_;  // the layout's
  std::vector<double> prefix_;       // frames() + 1
};

// Frames covered by the segments.
std::size_t frames_of(const std::vector<Segment>& segments);

// The 95 % percentile intervals of the means of several per-frame figures, all from the same
// `resamples` draws of the resampler (rng seeded with seed).
std::vector<Interval> mean_intervals(const Resampler& r, const std::vector<SeriesSums>& figures, int resamples,
                                     std::uint64_t seed);

// One method's per-frame values, one series per training seed (the same frames, layout order).
using SeedSeries = std::vector<SeriesSums>;

// The 95 % interval of the mean over seeds of the mean over frames of a, or, with b, of that
// difference a - b (paired: the same frames for both sides; each side's seeds drawn on their
// own). Each draw resamples the seeds with replacement, then the frames.
Interval seeded_interval(const Resampler& r, const SeedSeries& a, const SeedSeries* b, int resamples,
                         std::uint64_t seed);

// One side of a ratio of means (the domain gap, gap.hpp): its numerator's and its denominator's
// per-frame values, one series per training seed each (num on the numerator's layout, den on the
// denominator's). same_seeds: num[s] and den[s] come from the same model, so a draw of seeds
// serves both (they must then be as many).
struct RatioSide {
  SeedSeries num, den;
  bool same_seeds = false;
};

// The 95 % interval of the ratio a = (mean over seeds of the numerator's mean over frames) /
// (the same of the denominator) or, with b, of the difference of ratios a - b. Each draw takes
// the numerator's frames from num_r and the denominator's from den_r, or, without den_r (paired:
// both on the same frames), the same segments for both; then, per side, the seeds with
// replacement (once for both parts with same_seeds, else each part its own). b's parts use the
// same segments as a's (paired between the sides). No interval (NaN) when a draw's ratio is not
// finite (a denominator of 0, as a miss rate can have).
Interval ratio_interval(const Resampler& num_r, const Resampler* den_r, const RatioSide& a, const RatioSide* b,
                        int resamples, std::uint64_t seed);

}  // namespace dgkit::metrics
