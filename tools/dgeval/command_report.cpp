// dgeval report: one self-contained HTML file (docs/dgeval.md, "report").
#include <iostream>
#include <memory>

#include "../common/cli.hpp"
#include "commands.hpp"
#include "dgkit/core/error.hpp"
#include "dgkit/core/fs.hpp"
#include "dgkit/metrics/report.hpp"

namespace dgkit::tools::dgeval {

namespace {

struct ReportArgs {
  std::vector<std::string> runs;
  std::string output;
  std::vector<std::string> train;
  std::vector<metrics::TableMetric> metrics;
  bool no_diagnostics = false;
  MetricArgs metric;
  metrics::ReportOptions report;
};

// The report options of the arguments: the metric options also shape the diagnostics' future.
metrics::ReportOptions report_options(const ReportArgs& a) {
  metrics::ReportOptions ro = a.report;
  ro.eval = eval_options(a.metric);
  ro.train_domains = {a.train.begin(), a.train.end()};
  if (!a.metrics.empty()) ro.metrics = a.metrics;
  ro.diagnostics = !a.no_diagnostics;
  ro.diagnose.future = ro.eval.future;
  ro.diagnose.turn_threshold_rad = ro.eval.turn_threshold_rad;
  throw_if_invalid(ro.diagnose.check());
  return ro;
}

}  // namespace

void add_report(CLI::App& app) {
  auto a = std::make_shared<ReportArgs>();
  a->metric.eval.bootstrap = 1000;
  CLI::App* c = app.add_subcommand("report", "one self-contained HTML report: tables, figures, diagnostics, configs");
  c->add_option("runs", a->runs, "runs as METHOD,DATASET,PREDICTIONS.csv[,CONFIG.json]")->required();
  c->add_option("-o,--output", a->output, "HTML file to write")->required();
  c->add_option("--title", a->report.title, "page title")->capture_default_str();
  c->add_option("--train-env", a->train, "training domain(s), marked in the tables (repeatable)");
  add_enum(c, "--metric", a->metrics, metrics::kTableMetrics,
           "table metrics (repeatable; default ade fde minade minfde miss_rate)");
  c->add_flag("--no-diagnostics", a->no_diagnostics, "leave out the diagnostics section (reads no images)");
  c->add_option("--reference", a->report.reference,
                "the in-domain environment: adds the domain-gap section (the first --metric over it, as plot gap)");
  name_flag("reference", "--reference");
  add_eval_options(c, &a->metric);
  add_diagnose_sampling_options(c, &a->report.diagnose);
  c->callback([a] {
    const metrics::ReportOptions ro = report_options(*a);
    std::vector<metrics::ReportRun> rr;
    for (const auto& r : a->runs) rr.push_back(metrics::parse_report_run(r));
    const std::string html = metrics::render_report(rr, ro);
    write_file_atomic(a->output, html);
    std::cout << "wrote " << a->output << " (" << html.size() << " bytes, " << rr.size() << " runs)\n";
  });
}

}  // namespace dgkit::tools::dgeval
