#pragma once
// The formats of render_table() (compare_render.cpp), one function each, exposed to the unit tests.
#include <map>
#include <string>
#include <vector>

#include "dgkit/metrics/compare.hpp"

namespace dgkit::metrics::detail {

// A frame of a run: (sequence name, frame index).
using FrameKey = std::pair<std::string, std::int64_t>;

// A run's scored frames of one domain, keyed (sequence name, frame) in sorted order, that every
// seed scored; values[seed][i] the metric's per-frame value; rate_of each sequence's frame rate.
struct DomainFrames {
  std::vector<FrameKey> keys;
  std::vector<std::vector<double>> values;
  std::map<std::string, double> rate_of;
};
DomainFrames domain_frames(const std::vector<EvalReport>& seeds, const Dataset& ds, const std::string& env,
                           TableMetric metric);
// The keys as time series of their sequences.
SeriesLayout frames_layout(const DomainFrames& f);
// Keeps the keys (and values) of f that are in keys (both sorted).
void keep_keys(DomainFrames& f, const std::vector<FrameKey>& keys);
// The keys in both (sorted).
std::vector<FrameKey> common_keys(const std::vector<FrameKey>& a, const std::vector<FrameKey>& b);
// The mean over seeds of each frame's value.
std::vector<double> seed_mean(const DomainFrames& f);
// Each seed's values as prefix sums on layout (frames_layout(f)).
SeedSeries seed_series(const SeriesLayout& layout, const DomainFrames& f);
// The mean of v (NaN when empty).
double mean_of(const std::vector<double>& v);
// The interval of the mean over seeds (seeds, then blocks sized on the seed-mean series).
Interval seeded_cell_interval(const DomainFrames& f, const EvalOptions& o, std::uint64_t seed);
// a minus b on their common frames (paired; blocks sized on the difference series).
DiffCell paired_diff(DomainFrames a, DomainFrames b, const EvalOptions& o, std::uint64_t seed);
// The value (mean over seeds), seeds and seed sd of a cell from each seed's figures of the domain.
CompareCell seeds_cell(const std::vector<const Metrics*>& per_seed, TableMetric metric);

// A table's cell lookup and its best method per domain, computed once for a rendering.
class TableView {
 public:
  explicit TableView(const CompareTable& t);
  const CompareTable& table() const { return t_; }
  // The cell of (method, domain), or nullptr.
  const CompareCell* cell(const std::string& method, const std::string& domain) const;
  bool is_best(const std::string& method, const std::string& domain) const;
  bool is_train(const std::string& domain) const { return t_.train_domains.contains(domain); }
  // The difference of (method, domain) to the reference method, or nullptr.
  const DiffCell* diff(const std::string& method, const std::string& domain) const;
  // The methods with differences (all but the reference; none without one).
  std::vector<std::string> diff_methods() const;

 private:
  const CompareTable& t_;
  std::map<std::string, std::string> best_;
};

// "1.234" (3 decimals), "-" when not finite.
std::string table_number(double v, int digits = 3);
// The value and, when it has one, its interval: "1.200 [1.000, 1.400]"; with seeds
// "... (3 seeds, sd 0.050)".
std::string cell_text(const CompareCell& c);
// "+0.120 [+0.010, +0.230]": a difference and its interval, signed.
std::string diff_text(const DiffCell& d);
// The text table of the differences to the reference method ("" without one).
std::string diff_text_table(const TableView& v);
// Backslash before _ & % # $.
std::string latex_escape(const std::string& s);

std::string table_json(const TableView& v);
std::string table_csv(const TableView& v);
std::string table_md(const TableView& v);
std::string table_latex(const TableView& v);
std::string table_html(const TableView& v);
std::string table_text(const TableView& v);

// The text table's column widths: the method column, then one per domain (the longest of its
// header with the training mark and of its cells with the best mark).
std::vector<std::size_t> text_widths(const TableView& v);

}  // namespace dgkit::metrics::detail
