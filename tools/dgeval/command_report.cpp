// dgeval report: one self-contained HTML file (docs/dgeval.md, "report").
#include <iostream>
#include <memory>

#include "../common/cli.hpp"
#include "common.hpp"
#include "dgkit/core/error.hpp"
#include "dgkit/core/fs.hpp"
#include "dgkit/core/text.hpp"
#include "dgkit/metrics/report.hpp"

namespace dgkit::tools::dgeval {

void add_report(CLI::App& app) {
  auto a = std::make_shared<Args>();
  a->eval.bootstrap = 1000;
  auto runs = std::make_shared<std::vector<std::string>>();
  auto train = std::make_shared<std::vector<std::string>>();
  auto mets = std::make_shared<std::vector<std::string>>();
  auto ro = std::make_shared<metrics::ReportOptions>();
  auto no_diag = std::make_shared<bool>(false);
  CLI::App* c = app.add_subcommand("report", "one self-contained HTML report: tables, figures, diagnostics, configs");
  c->add_option("runs", *runs, "runs as METHOD,DATASET,PREDICTIONS.csv[,CONFIG.json]")->required();
  c->add_option("-o,--output", a->output, "HTML file to write")->required();
  c->add_option("--title", ro->title, "page title")->capture_default_str();
  c->add_option("--train-env", *train, "training domain(s), marked in the tables (repeatable)");
  c->add_option("--metric", *mets, "table metrics (repeatable; default ade fde minade minfde miss_rate)");
  c->add_flag("--no-diagnostics", *no_diag, "leave out the diagnostics section (reads no images)");
  add_eval_options(c, a.get());
  add_diagnose_sampling_options(c, &ro->diagnose);
  c->callback([a, runs, train, mets, ro, no_diag] {
    check_common(*a);
    ro->eval = to_eval_options(*a);
    ro->train_domains = {train->begin(), train->end()};
    if (!mets->empty()) {
      ro->metrics.clear();
      for (const auto& m : *mets) ro->metrics.push_back(metrics::parse_table_metric(m));
    }
    ro->diagnostics = !*no_diag;
    ro->diagnose.future = ro->eval.future;
    ro->diagnose.turn_threshold_rad = ro->eval.turn_threshold_rad;
    if (std::string e = ro->diagnose.check(); !e.empty()) throw UsageError(e);
    std::vector<metrics::ReportRun> rr;
    for (const auto& r : *runs) {
      const auto parts = text::split(r, ',');
      if (parts.size() == 4) {
        if (parts[3].empty()) throw UsageError("run '" + r + "': empty CONFIG.json");
        rr.push_back({metrics::parse_run_spec(r.substr(0, r.rfind(','))), std::string(parts[3])});
      } else {
        rr.push_back({metrics::parse_run_spec(r), {}});
      }
    }
    const std::string html = metrics::render_report(rr, *ro);
    write_file_atomic(a->output, html);
    std::cout << "wrote " << a->output << " (" << html.size() << " bytes, " << rr.size() << " runs)\n";
  });
}

}  // namespace dgkit::tools::dgeval
