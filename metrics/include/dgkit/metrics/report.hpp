#pragma once
// dgeval report: one self-contained HTML file (docs/dgeval.md, "report") — comparison tables,
// per-domain tables with intervals, figures embedded as data: URIs, domain-shift diagnostics,
// and summaries of every dataset manifest and every run's training config. No external URL.
#include <cstdint>
#include <filesystem>
#include <set>
#include <span>
#include <string>
#include <vector>

#include "dgkit/metrics/compare.hpp"
#include "dgkit/metrics/diagnose.hpp"

namespace dgkit::metrics {

struct ReportRun {
  RunSpec spec;
  std::string config;  // dgtrain config.json of the run; empty: discovered (find_run_config)
};

// Parses "METHOD,DATASET,PREDICTIONS.csv[,CONFIG.json]"; throws UsageError naming the spec.
ReportRun parse_report_run(const std::string& spec);

struct ReportOptions {
  std::string title = "dgeval report";
  EvalOptions eval;                     // by is forced to env
  std::set<std::string> train_domains;  // marked columns
  std::vector<TableMetric> metrics{TableMetric::kAde, TableMetric::kFde, TableMetric::kMinade, TableMetric::kMinfde,
                                   TableMetric::kMissRate};
  bool diagnostics = true;  // the diagnostics section (reads images and crops)
  // The in-domain environment of the domain-gap section (gap.hpp: the first of metrics over
  // it, per method and domain); "" leaves the section out.
  std::string reference;
  DiagnoseOptions diagnose;
};

// The dgtrain config.json beside the predictions file, or in its parent folder (a run folder
// with the predictions in a subfolder); empty when neither exists.
std::string find_run_config(const RunSpec& run);

// RFC 4648 base64 (OpenSSL), for data: URIs.
std::string base64(std::span<const std::uint8_t> bytes);

// The whole HTML document. Throws UsageError/DataError like compare and diagnose do, and
// DataError for a config that is not a JSON object.
std::string render_report(const std::vector<ReportRun>& runs, const ReportOptions& opts);

}  // namespace dgkit::metrics
