// Block and cluster bootstrap of per-frame figures (bootstrap.hpp).
#include "dgkit/metrics/bootstrap.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace dgkit::metrics {

namespace {

// Autocovariances of x (mean removed, divided by n) at lags 0..max_lag.
std::vector<double> autocovariances(const double* x, std::size_t n, std::size_t max_lag) {
  const double mean = std::accumulate(x, x + n, 0.0) / static_cast<double>(n);
  std::vector<double> acv(max_lag + 1, 0.0);
  for (std::size_t k = 0; k <= max_lag && k < n; ++k) {
    double s = 0;
    for (std::size_t t = 0; t + k < n; ++t) s += (x[t] - mean) * (x[t + k] - mean);
    acv[k] = s / static_cast<double>(n);
  }
  return acv;
}

// Politis & White's bandwidth: twice the first lag m after which kn consecutive
// autocorrelations are insignificant (below 2 sqrt(log10(n) / n)), at most m_max.
std::size_t flat_top_bandwidth(const std::vector<double>& acv, std::size_t n, std::size_t kn, std::size_t m_max) {
  const double bound = 2.0 * std::sqrt(std::log10(static_cast<double>(n)) / static_cast<double>(n));
  std::size_t m_hat = m_max;
  for (std::size_t m = 1; m <= m_max; ++m) {
    bool quiet = true;
    for (std::size_t k = m; k < m + kn && quiet; ++k) quiet = std::abs(acv[k] / acv[0]) < bound;
    if (quiet) {
      m_hat = m;
      break;
    }
  }
  return std::min(2 * m_hat, m_max);
}

double flat_top(double t) {
  t = std::abs(t);
  return t <= 0.5 ? 1.0 : t <= 1.0 ? 2.0 * (1.0 - t) : 0.0;
}

// The sum of the circular run [start, start + len) of a sequence of n frames from prefix sums
// p (p[0] = 0 at the sequence's first frame).
double circular_sum(const double* p, std::size_t n, std::size_t start, std::size_t len) {
  if (start + len <= n) return p[start + len] - p[start];
  return (p[n] - p[start]) + (p[start + len - n] - p[0]);
}

}  // namespace

Interval percentile_interval(std::vector<double> values) {
  if (values.empty()) return {};
  std::sort(values.begin(), values.end());
  const auto at = [&](double q) {
    const double pos = q * static_cast<double>(values.size() - 1);
    const auto lo = static_cast<std::size_t>(std::floor(pos));
    const auto hi = std::min(lo + 1, values.size() - 1);
    return values[lo] + (pos - static_cast<double>(lo)) * (values[hi] - values[lo]);
  };
  return {at(0.025), at(0.975)};
}

void SeriesLayout::add(std::size_t n, double rate) {
  starts.push_back(starts.back() + n);
  rate_hz.push_back(rate);
}

double politis_white_block(const double* x, std::size_t n) {
  if (n < 8) return 1.0;
  const double nd = static_cast<double>(n);
  const auto kn = static_cast<std::size_t>(std::max(5.0, std::ceil(std::sqrt(std::log10(nd)))));
  const auto m_max = static_cast<std::size_t>(std::ceil(std::sqrt(nd))) + kn;
  const std::vector<double> acv = autocovariances(x, n, m_max + kn);
  if (!(acv[0] > 0)) return 1.0;
  const std::size_t m = flat_top_bandwidth(acv, n, kn, m_max);
  double g = 0, g0 = acv[0];  // G = sum lambda(k/M) |k| R(k), g(0) = sum lambda(k/M) R(k) over -M..M
  for (std::size_t k = 1; k <= m; ++k) {
    const double w = flat_top(static_cast<double>(k) / static_cast<double>(m));
    g += 2.0 * w * static_cast<double>(k) * acv[k];
    g0 += 2.0 * w * acv[k];
  }
  const double d = 4.0 / 3.0 * g0 * g0;  // circular block bootstrap (Patton et al. 2009)
  const double b_max = std::ceil(std::min(3.0 * std::sqrt(nd), nd / 3.0));
  if (!(d > 0)) return b_max;
  const double b = std::cbrt(2.0 * g * g / d) * std::cbrt(nd);
  return std::clamp(b, 1.0, b_max);
}

std::vector<std::size_t> block_lengths(const SeriesLayout& layout, const std::vector<double>& values,
                                       const BlockRule& rule) {
  std::vector<std::size_t> out(layout.sequences(), 1);
  if (rule.method == IntervalMethod::kIid) return out;
  for (std::size_t s = 0; s < layout.sequences(); ++s) {
    const std::size_t n = layout.length(s);
    double len = 0;
    if (rule.block_s > 0) {
      len = std::round(rule.block_s * layout.rate_hz[s]);
    } else {
      const double horizon = std::ceil(rule.horizon_s * layout.rate_hz[s] - 1e-9);
      len = std::max(horizon, std::round(politis_white_block(values.data() + layout.starts[s], n)));
    }
    const double third = std::ceil(static_cast<double>(n) / 3.0);
    out[s] = static_cast<std::size_t>(std::max(1.0, std::min(len, third)));
  }
  return out;
}

Resampler::Resampler(SeriesLayout layout, std::vector<std::size_t> block, IntervalMethod method)
    : layout_(std::move(layout)), block_(std::move(block)), method_(method) {
  block_.resize(layout_.sequences(), 1);
}

void Resampler::draw(std::mt19937_64& rng, std::vector<Segment>& out) const {
  out.clear();
  const std::size_t n_all = layout_.frames();
  if (n_all == 0) return;
  if (method_ == IntervalMethod::kIid) {
    std::uniform_int_distribution<std::size_t> pick(0, n_all - 1);
    for (std::size_t i = 0; i < n_all; ++i) {
      const std::size_t f = pick(rng);
      const auto s = static_cast<std::size_t>(std::upper_bound(layout_.starts.begin(), layout_.starts.end(), f) -
                                              layout_.starts.begin() - 1);
      out.push_back({static_cast<std::uint32_t>(s), static_cast<std::uint32_t>(f - layout_.starts[s]), 1});
    }
    return;
  }
  const std::size_t seqs = layout_.sequences();
  std::uniform_int_distribution<std::size_t> pick_seq(0, seqs - 1);
  for (std::size_t c = 0; c < seqs; ++c) {
    const std::size_t s = seqs > 1 ? pick_seq(rng) : 0;
    const std::size_t n = layout_.length(s), len = block_[s];
    if (n == 0) continue;
    std::uniform_int_distribution<std::size_t> pick_start(0, n - 1);
    for (std::size_t covered = 0; covered < n; covered += len)
      out.push_back({static_cast<std::uint32_t>(s), static_cast<std::uint32_t>(pick_start(rng)),
                     static_cast<std::uint32_t>(std::min(len, n - covered))});
  }
}

double Resampler::mean_block_s() const {
  if (method_ == IntervalMethod::kIid || layout_.frames() == 0) return NAN;
  double s = 0;
  for (std::size_t i = 0; i < layout_.sequences(); ++i)
    s += static_cast<double>(layout_.length(i)) * static_cast<double>(block_[i]) / layout_.rate_hz[i];
  return s / static_cast<double>(layout_.frames());
}

SeriesSums::SeriesSums(const SeriesLayout& layout, const std::vector<double>& values) : starts_(layout.starts) {
  prefix_.assign(layout.frames() + 1, 0.0);
  for (std::size_t f = 0; f < layout.frames(); ++f) prefix_[f + 1] = prefix_[f] + values[f];
}

double SeriesSums::sum(const std::vector<Segment>& segments) const {
  double total = 0;
  for (const Segment& g : segments)
    total += circular_sum(prefix_.data() + starts_[g.seq], starts_[g.seq + 1] - starts_[g.seq], g.start, g.len);
  return total;
}

std::size_t frames_of(const std::vector<Segment>& segments) {
  std::size_t n = 0;
  for (const Segment& g : segments) n += g.len;
  return n;
}

std::vector<Interval> mean_intervals(const Resampler& r, const std::vector<SeriesSums>& figures, int resamples,
                                     std::uint64_t seed) {
  std::vector<Interval> out(figures.size());
  if (resamples <= 0 || r.layout().frames() == 0) return out;
  std::mt19937_64 rng(seed);
  std::vector<std::vector<double>> means(figures.size());
  std::vector<Segment> segs;
  for (int b = 0; b < resamples; ++b) {
    r.draw(rng, segs);
    const auto n = static_cast<double>(frames_of(segs));
    for (std::size_t i = 0; i < figures.size(); ++i) means[i].push_back(figures[i].sum(segs) / n);
  }
  for (std::size_t i = 0; i < figures.size(); ++i) out[i] = percentile_interval(std::move(means[i]));
  return out;
}

Interval seeded_interval(const Resampler& r, const SeedSeries& a, const SeedSeries* b, int resamples,
                         std::uint64_t seed) {
  if (resamples <= 0 || r.layout().frames() == 0 || a.empty() || (b && b->empty())) return {};
  std::mt19937_64 rng(seed);
  std::vector<double> stats;
  std::vector<Segment> segs;
  const auto side = [&](const SeedSeries& s) {  // mean over drawn seeds of the resample's sum
    std::uniform_int_distribution<std::size_t> pick(0, s.size() - 1);
    double total = 0;
    for (std::size_t i = 0; i < s.size(); ++i) total += s[s.size() > 1 ? pick(rng) : 0].sum(segs);
    return total / static_cast<double>(s.size());
  };
  for (int k = 0; k < resamples; ++k) {
    r.draw(rng, segs);
    const auto n = static_cast<double>(frames_of(segs));
    const double va = side(a);
    stats.push_back((b ? va - side(*b) : va) / n);
  }
  return percentile_interval(std::move(stats));
}

namespace {

// Seed indices drawn with replacement (the one seed when there is one).
void draw_seeds(std::mt19937_64& rng, std::size_t n, std::vector<std::size_t>& out) {
  out.resize(n);
  std::uniform_int_distribution<std::size_t> pick(0, n - 1);
  for (auto& i : out) i = n > 1 ? pick(rng) : 0;
}

// The mean over the drawn seeds of the series' sums over the segments.
double seeds_sum(const SeedSeries& s, const std::vector<std::size_t>& drawn, const std::vector<Segment>& segs) {
  double total = 0;
  for (std::size_t i : drawn) total += s[i].sum(segs);
  return total / static_cast<double>(drawn.size());
}

// One resample's ratio of a side: the numerator over num_segs, the denominator over den_segs.
double side_ratio(std::mt19937_64& rng, const RatioSide& side, const std::vector<Segment>& num_segs,
                  const std::vector<Segment>& den_segs, std::vector<std::size_t>& drawn) {
  draw_seeds(rng, side.num.size(), drawn);
  const double num = seeds_sum(side.num, drawn, num_segs) / static_cast<double>(frames_of(num_segs));
  if (!side.same_seeds) draw_seeds(rng, side.den.size(), drawn);
  const double den = seeds_sum(side.den, drawn, den_segs) / static_cast<double>(frames_of(den_segs));
  return num / den;
}

}  // namespace

Interval ratio_interval(const Resampler& num_r, const Resampler* den_r, const RatioSide& a, const RatioSide* b,
                        int resamples, std::uint64_t seed) {
  const auto usable = [](const RatioSide& s) {
    return !s.num.empty() && !s.den.empty() && (!s.same_seeds || s.num.size() == s.den.size());
  };
  if (resamples <= 0 || num_r.layout().frames() == 0 || (den_r && den_r->layout().frames() == 0) || !usable(a) ||
      (b && !usable(*b)))
    return {};
  std::mt19937_64 rng(seed);
  std::vector<double> stats;
  std::vector<Segment> num_segs, den_segs;
  std::vector<std::size_t> drawn;
  for (int k = 0; k < resamples; ++k) {
    num_r.draw(rng, num_segs);
    if (den_r) den_r->draw(rng, den_segs);
    const std::vector<Segment>& ds = den_r ? den_segs : num_segs;
    const double ra = side_ratio(rng, a, num_segs, ds, drawn);
    stats.push_back(b ? ra - side_ratio(rng, *b, num_segs, ds, drawn) : ra);
    if (!std::isfinite(stats.back())) return {};  // a denominator of 0 (a miss rate): no interval
  }
  return percentile_interval(std::move(stats));
}

}  // namespace dgkit::metrics
