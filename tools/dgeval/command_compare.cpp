// dgeval compare: the cross-domain table, methods x test domains (docs/dgeval.md, "compare").
#include <memory>

#include "../common/cli.hpp"
#include "commands.hpp"
#include "dgkit/metrics/compare.hpp"

namespace dgkit::tools::dgeval {

namespace {

struct CompareArgs {
  std::vector<std::string> runs;
  std::vector<std::string> train;
  metrics::TableMetric metric = metrics::TableMetric::kAde;
  metrics::TableFormat format = metrics::TableFormat::kText;
  std::string output;
  std::string vs;
  MetricArgs metric_options;
};

}  // namespace

void add_table_by_options(CLI::App* c, MetricArgs* a) {
  a->eval.by = metrics::GroupBy::kEnv;
  add_enum(c, "--by", a->eval.by, metrics::kTableGroupBys,
           "the columns: env (test domains) or tag (ENV/TAG: each domain's frames per tag, --tags)");
  add_tags_option(c, a);
}

metrics::CompareTable score_table(const std::vector<metrics::RunSpec>& specs, const metrics::EvalOptions& eo,
                                  metrics::TableMetric metric, const std::set<std::string>& train,
                                  const std::string& vs) {
  if (specs.empty()) throw UsageError("compare: give at least one run METHOD,DATASET,PREDICTIONS.csv");
  const metrics::ScoredRuns scored = metrics::score_runs(specs, eo);
  if (eo.by == metrics::GroupBy::kTag) warn_unmatched_tags(scored.tags, "the runs' datasets");
  return metrics::make_table(scored, metric, train, vs);
}

void add_compare(CLI::App& app) {
  auto a = std::make_shared<CompareArgs>();
  CLI::App* c = app.add_subcommand("compare",
                                   "cross-domain table: methods x test domains (environments), best per column marked");
  c->add_option("runs", a->runs,
                "runs as METHOD,DATASET,PREDICTIONS.csv; one file per seed: METHOD,DATASET,P1.csv+P2.csv")
      ->required();
  c->add_option("--vs", a->vs,
                "reference method: every other method's paired difference to it per domain, with intervals "
                "(1000 resamples unless --bootstrap says otherwise)");
  name_flag("vs", "--vs");
  add_enum(c, "--metric", a->metric, metrics::kTableMetrics,
           "ade, fde, long_err, lat_err, minade, minfde, miss_rate or brier_minfde");
  c->add_option("--train-env", a->train, "training domain(s), marked in the table (repeatable)");
  add_enum(c, "--format", a->format, metrics::kTableFormats, "text, md, csv, json or latex");
  c->add_option("-o,--output", a->output, "write the table here instead of stdout");
  add_table_by_options(c, &a->metric_options);
  add_eval_options(c, &a->metric_options);
  c->callback([a] {
    metrics::EvalOptions eo = eval_options(a->metric_options);
    if (!a->vs.empty() && eo.bootstrap == 0) eo.bootstrap = 1000;
    std::vector<metrics::RunSpec> specs;
    for (const auto& r : a->runs) specs.push_back(metrics::parse_run_spec(r));
    const auto table = score_table(specs, eo, a->metric, {a->train.begin(), a->train.end()}, a->vs);
    emit(a->output, metrics::render_table(table, a->format));
  });
}

}  // namespace dgkit::tools::dgeval
