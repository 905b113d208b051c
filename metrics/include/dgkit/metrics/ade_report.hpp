#pragma once
// The report of `dgeval ade` (docs/dgeval.md, "Output"): a table, CSV or the JSON of ade_json.hpp.
#include <string>
#include <utility>
#include <vector>

#include "dgkit/core/enum_table.hpp"
#include "dgkit/metrics/ade.hpp"

namespace dgkit::metrics {

enum class AdeFormat { kTable, kJson, kCsv };
inline constexpr auto kAdeFormats =
    make_enum_table<AdeFormat>({{AdeFormat::kTable, "text"},
                                {AdeFormat::kJson, "json"},
                                {AdeFormat::kCsv, "csv"},
                                {AdeFormat::kTable, "table"}});  // "table": the older name of text

// The report of r (scored with eo) in format; dataset and predictions are the names to print.
std::string render_ade(const EvalReport& r, const EvalOptions& eo, AdeFormat format, const std::string& dataset,
                       const std::string& predictions);

// The rows of a report: "all", then "BY=GROUP" per group in key order.
std::vector<std::pair<std::string, const Metrics*>> ade_rows(const EvalReport& r);

// group,ade,fde,...,k (and ade_lo,ade_hi,fde_lo,fde_hi,ci_block_s with bootstrap intervals); empty fields
// for values that are not finite.
std::string ade_csv(const EvalReport& r, const EvalOptions& eo);

// The table: a header naming the predictions, dataset, future and mask; a row per group (the
// multi-modal columns when k > 1, the intervals with bootstrap); the k/miss conventions; skip
// reasons and frames without a prediction.
std::string ade_table(const EvalReport& r, const EvalOptions& eo, const std::string& dataset,
                      const std::string& predictions);

// A row of the table (without the newline).
std::string ade_table_row(const std::string& group, const Metrics& m, bool multi, bool ci);

// "1.234" (3 decimals), "-" when not finite.
std::string ade_number(double v);

// The line that says how the intervals were drawn ("95% intervals: blocks of 3.000 s within
// sequences ..."), block_s the mean block length resampled.
std::string interval_note(const EvalOptions& eo, double block_s);
// "tags: M of N rows of FILES named a frame of the dataset (...)" (by = tag).
std::string tags_note(const TagSummary& s);
// "16 points over 3 s" or "16 points from 0 to 2.8125 s (paper grid)".
std::string grid_text(const EvalOptions& eo);

}  // namespace dgkit::metrics
