#pragma once
// The figures of dgeval plot and dgeval report: each a PNG and the plotted numbers as CSV.
#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "dgkit/core/enum_table.hpp"
#include "dgkit/metrics/compare.hpp"
#include "dgkit/metrics/diagnose.hpp"
#include "dgkit/metrics/gap.hpp"
#include "dgkit/metrics/plot.hpp"

namespace dgkit::metrics {

struct Figure {
  std::vector<std::uint8_t> png;
  std::string csv;  // the numbers drawn, one row per point/bar
};

// Error against horizon, one line per method (its runs pooled: Σ err·n / Σ n at each query
// time), or per (method, domain) with by_domain. CSV: method,domain,t,err,n.
Figure horizon_figure(const ScoredRuns& runs, bool by_domain);

// A metric per domain as grouped bars (one colour per method) with the 95 % bootstrap
// intervals as error bars where the table has them (with seeds: the mean over seeds and the
// seed-and-block interval). CSV: method,domain,metric,value,ci_lo,ci_hi,scored,seeds,seed_sd.
Figure domain_figure(const CompareTable& table);
// Every method's paired difference to the table's reference method (CompareTable::vs, else a
// UsageError) per domain, as bars with their intervals.
// CSV: method,domain,metric,vs,diff,ci_lo,ci_hi,frames,excludes_zero.
Figure difference_figure(const CompareTable& table);

// The domain gap (gap.hpp): each method's ratio per test domain as grouped bars with their
// intervals and a line at 1, domains with an unpaired ratio marked "(unpaired)"; with the table's
// vs, a second chart below of the differences of ratios to it, a line at 0. CSV: gap_csv.
Figure gap_figure(const GapTable& table);

// Diagnostics: speed or curvature (share of frames per histogram bin, a line per domain), turns
// (share of each turn class, bars per domain). CSV: env,bin_lo,bin_hi,share or env,class,share.
enum class DiagnosticsFigure { kSpeed, kCurvature, kTurns };
inline constexpr auto kDiagnosticsFigures =
    make_enum_table<DiagnosticsFigure>({{DiagnosticsFigure::kSpeed, "speed"},
                                        {DiagnosticsFigure::kCurvature, "curvature"},
                                        {DiagnosticsFigure::kTurns, "turns"}});
Figure diagnostics_figure(const Diagnostics& d, DiagnosticsFigure which);
// which: a kDiagnosticsFigures name; OptionError "which = NAME: ..." otherwise.
Figure diagnostics_figure(const Diagnostics& d, const std::string& which);

struct OverlayRequest {
  const Dataset* dataset = nullptr;
  std::string sequence;
  std::int64_t index = 0;
  std::vector<std::pair<std::string, const Predictions*>> methods;  // label, predictions
  std::string routemaps = "default";                                // crop set; no crop panel when the dataset has none
  FutureOptions future;
};
// Camera image | route-map crop with the ground-truth future (black) and every method's modes
// (the most probable solid, others dashed) | top-down axes. CSV: source,mode,prob,t,x,y.
// Throws OptionError (sequence, index) for a frame not in the dataset, DataError for an
// unreadable image or crop.
Figure overlay_figure(const OverlayRequest& r);

// Writes FILE.png and the CSV beside it (FILE.csv), both atomically.
void write_figure(const std::filesystem::path& png, const Figure& f);

}  // namespace dgkit::metrics
