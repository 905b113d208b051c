#include "dgkit/metrics/report.hpp"

#include <openssl/evp.h>

#include <cmath>
#include <set>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "dgkit/core/error.hpp"
#include "dgkit/core/fs.hpp"
#include "dgkit/core/text.hpp"
#include "dgkit/core/version.hpp"
#include "dgkit/metrics/figures.hpp"
#include "dgkit/metrics/gap.hpp"

namespace fs = std::filesystem;

namespace dgkit::metrics {

std::string base64(std::span<const std::uint8_t> bytes) {
  std::string out(4 * ((bytes.size() + 2) / 3) + 1, '\0');
  const int n =
      EVP_EncodeBlock(reinterpret_cast<unsigned char*>(out.data()), bytes.data(), static_cast<int>(bytes.size()));
  out.resize(static_cast<std::size_t>(n));
  return out;
}

ReportRun parse_report_run(const std::string& spec) {
  const auto parts = text::split(spec, ',');
  if (parts.size() != 4) return {parse_run_spec(spec), {}};
  if (parts[3].empty()) throw UsageError("run '" + spec + "': empty CONFIG.json");
  return {parse_run_spec(spec.substr(0, spec.rfind(','))), std::string(parts[3])};
}

std::string find_run_config(const RunSpec& run) {
  const fs::path dir = fs::absolute(run.predictions).parent_path();
  for (const fs::path& p : {dir / "config.json", dir.parent_path() / "config.json"})
    if (fs::is_regular_file(p)) return p.string();
  return {};
}

namespace {

using html = std::string;
const auto esc = html_escape;

std::string num(double v, int digits = 3) {
  if (!std::isfinite(v)) return "&ndash;";
  char b[32];
  std::snprintf(b, sizeof b, "%.*f", digits, v);
  return b;
}

std::string with_ci(double v, const Interval& ci) {
  std::string s = num(v);
  if (std::isfinite(ci.lo)) s += " <span class=\"ci\">[" + num(ci.lo) + ", " + num(ci.hi) + "]</span>";
  return s;
}

html img(const Figure& f, const std::string& id, const std::string& alt) {
  return "<figure id=\"" + id + "\"><img alt=\"" + esc(alt) + "\" src=\"data:image/png;base64," +
         base64(std::span<const std::uint8_t>(f.png.data(), f.png.size())) + "\"><figcaption>" + esc(alt) +
         "</figcaption></figure>\n";
}

std::string json_scalar(const nlohmann::json& v) {
  if (v.is_string()) return v.get<std::string>();
  if (v.is_array() && v.size() <= 12) {
    bool scalars = true;
    for (const auto& e : v) scalars = scalars && !e.is_structured();
    if (scalars) {
      std::string s;
      for (const auto& e : v) s += (s.empty() ? "" : ", ") + json_scalar(e);
      return s;
    }
  }
  return v.dump();
}

// key/value rows of a JSON object, nested objects flattened with dotted keys (two levels).
void flatten(const nlohmann::json& j, const std::string& prefix, int depth, html& out) {
  for (const auto& [k, v] : j.items()) {
    const std::string key = prefix.empty() ? k : prefix + "." + k;
    if (v.is_object() && depth < 2)
      flatten(v, key, depth + 1, out);
    else
      out += "<tr><th>" + esc(key) + "</th><td>" + esc(json_scalar(v)) + "</td></tr>\n";
  }
}

html run_domain_table(std::size_t i, const RunSpec& r, const EvalReport& rep) {
  html out =
      "<table class=\"domains\" id=\"run-" + std::to_string(i) + "\">\n<caption>" + esc(r.method) + " on " +
      esc(r.dataset) + " (" + esc(r.predictions) +
      ")</caption>\n<thead><tr><th>domain</th><th>ADE [m]</th>"
      "<th>FDE [m]</th><th>long [m]</th><th>lat [m]</th><th>minADE_k [m]</th><th>minFDE_k [m]</th>"
      "<th>miss rate</th><th>brier-minFDE [m]</th><th>k</th><th>scored</th><th>skipped</th></tr></thead>\n<tbody>\n";
  const auto row = [&](const std::string& name, const Metrics& m) {
    out += "<tr><th>" + esc(name) + "</th><td class=\"ade\">" + with_ci(m.ade, m.ade_ci) + "</td><td>" +
           with_ci(m.fde, m.fde_ci) + "</td><td>" + num(m.long_err) + "</td><td>" + num(m.lat_err) + "</td><td>" +
           with_ci(m.minade, m.minade_ci) + "</td><td>" + with_ci(m.minfde, m.minfde_ci) + "</td><td>" +
           num(m.miss_rate) + "</td><td>" + num(m.brier_minfde) + "</td><td>" + std::to_string(m.k) + "</td><td>" +
           std::to_string(m.scored) + "</td><td>" + std::to_string(m.skipped) + "</td></tr>\n";
  };
  for (const auto& [env, m] : rep.groups) row(env, m);
  row("all", rep.all);
  out += "</tbody>\n</table>\n";
  return out;
}

html dataset_summary(std::size_t i, const std::string& name, const Dataset& ds) {
  const Manifest& m = ds.manifest;
  std::int64_t frames = 0;
  std::set<std::string> envs;
  for (const auto& s : ds.sequences) frames += static_cast<std::int64_t>(s.frames.size()), envs.insert(s.info.env);
  std::string env_list;
  for (const auto& e : envs) env_list += (env_list.empty() ? "" : ", ") + e;
  html out = "<section class=\"dataset\" id=\"dataset-" + std::to_string(i) + "\"><h3>" + esc(name) +
             "</h3>\n"
             "<table class=\"kv\"><tbody>\n<tr><th>source</th><td>" +
             esc(m.source_kind) +
             "</td></tr>\n"
             "<tr><th>frame</th><td>" +
             esc(std::string(to_string(m.frame))) +
             "</td></tr>\n"
             "<tr><th>images</th><td>" +
             esc(m.image_mode) +
             (m.image_width > 0 ? ", " + std::to_string(m.image_width) + "&times;" + std::to_string(m.image_height)
                                : std::string()) +
             "</td></tr>\n<tr><th>sequences</th><td>" + std::to_string(ds.sequences.size()) +
             "</td></tr>\n"
             "<tr><th>frames</th><td>" +
             std::to_string(frames) +
             "</td></tr>\n"
             "<tr><th>environments</th><td>" +
             esc(env_list) +
             "</td></tr>\n"
             "<tr><th>QA findings</th><td>" +
             std::to_string(m.qa.size()) + "</td></tr>\n";
  const auto prov = nlohmann::json::parse(m.provenance_json, nullptr, false);
  if (prov.is_object()) {
    if (prov.contains("dgkit_version"))
      out += "<tr><th>provenance: dgkit</th><td>" + esc(json_scalar(prov["dgkit_version"])) + "</td></tr>\n";
    if (prov.contains("command_line") && prov["command_line"].is_array()) {
      std::string cl;
      for (const auto& a : prov["command_line"]) cl += (cl.empty() ? "" : " ") + json_scalar(a);
      out += "<tr><th>provenance: command</th><td><code>" + esc(cl) + "</code></td></tr>\n";
    }
  }
  out +=
      "</tbody></table>\n<table class=\"sequences\"><thead><tr><th>sequence</th><th>env</th><th>frames</th>"
      "<th>source</th></tr></thead><tbody>\n";
  for (const auto& s : ds.sequences)
    out += "<tr><td>" + esc(s.info.name) + "</td><td>" + esc(s.info.env) + "</td><td>" +
           std::to_string(s.frames.size()) + "</td><td>" + esc(s.info.source) + "</td></tr>\n";
  out += "</tbody></table></section>\n";
  return out;
}

html run_summary(std::size_t i, const ReportRun& r) {
  const std::string cfg = r.config.empty() ? find_run_config(r.spec) : r.config;
  html out = "<section class=\"run\" id=\"config-" + std::to_string(i) + "\"><h3>" + esc(r.spec.method) + " on " +
             esc(r.spec.dataset) + "</h3>\n<table class=\"kv\"><tbody>\n<tr><th>predictions</th><td>" +
             esc(r.spec.predictions) + "</td></tr>\n<tr><th>config</th><td>" +
             (cfg.empty() ? std::string("none found beside the predictions") : esc(cfg)) + "</td></tr>\n";
  if (!cfg.empty()) {
    const auto j = nlohmann::json::parse(read_file(cfg), nullptr, false);
    if (j.is_discarded() || !j.is_object()) throw DataError(cfg, 0, "expected a JSON object (dgtrain config.json)");
    flatten(j, "", 0, out);
  }
  out += "</tbody></table></section>\n";
  return out;
}

constexpr const char* kStyle = R"(<style>
body{font-family:sans-serif;margin:2em;max-width:1400px;color:#222}
table{border-collapse:collapse;margin:0.5em 0 1.5em}th,td{border:1px solid #ccc;padding:3px 8px;text-align:right}
th{background:#f3f3f3}caption{text-align:left;font-weight:bold;padding:4px 0}
table.kv th,table.kv td,table.sequences td{text-align:left}td.best{background:#e6f2e6}
.ci{color:#666;font-size:85%}figure{display:inline-block;margin:0 1em 1em 0}img{max-width:100%}
code{font-size:90%}
</style>
)";

// The settings paragraph: version, ground truth, conventions, bootstrap.
html settings(const EvalOptions& eo) {
  return "<p id=\"settings\">dgkit " + esc(kVersion) + "; ground truth: " + std::to_string(eo.future.points) +
         " points over " + esc(text::format_double(eo.future.horizon_s)) + " s (max gap " +
         esc(text::format_double(eo.future.max_gap_s)) + " s); mask: " + esc(to_string(eo.mask)) +
         "; minADE: " + to_string(eo.minade) + "; miss: " + to_string(eo.miss) + " &gt; " +
         esc(text::format_double(eo.miss_threshold_m)) + " m; " +
         (eo.bootstrap > 0 ? "95 % percentile bootstrap intervals, " + std::to_string(eo.bootstrap) +
                                 " resamples, seed " + std::to_string(eo.seed)
                           : std::string("no bootstrap intervals")) +
         ". Metric definitions: docs/dgeval.md.</p>\n";
}

// The figures section: horizon curves and a bar chart per table.
html figures(const ScoredRuns& scored, const std::vector<CompareTable>& tables) {
  html out = "<h2 id=\"figures\">Figures</h2>\n";
  out += img(horizon_figure(scored, false), "fig-horizon", "Error against horizon per method");
  out += img(horizon_figure(scored, true), "fig-horizon-domains", "Error against horizon per method and domain");
  for (const auto& t : tables)
    out += img(domain_figure(t), "fig-domains-" + t.metric, t.metric + " per test domain, a bar per method");
  return out;
}

// The domain-gap section: the table and figure of the first table metric over the reference.
html gap_section(const ScoredRuns& scored, TableMetric metric, const std::string& reference) {
  const GapTable t = gap_table(scored, metric, reference);
  return "<h2 id=\"gap\">Domain gap relative to " + esc(reference) + "</h2>\n" + gap_html(t) +
         img(gap_figure(t), "fig-gap", t.metric + " per test domain over " + reference + ", a bar per method");
}

// The diagnostics section of every dataset the runs read.
html diagnostics(const ScoredRuns& scored, const DiagnoseOptions& opts) {
  std::vector<const Dataset*> dss;
  for (const auto& [name, ds] : scored.datasets) dss.push_back(&ds);
  const Diagnostics dg = diagnose(dss, opts);
  html out = "<h2 id=\"diagnostics-section\">Domain-shift diagnostics</h2>\n" + render_diagnostics_html(dg);
  for (const auto& [w, which] : kDiagnosticsFigures.spellings())
    out += img(diagnostics_figure(dg, which), "fig-diag-" + w, w + " per domain");
  return out;
}

}  // namespace

std::string render_report(const std::vector<ReportRun>& runs, const ReportOptions& opts) {
  std::vector<RunSpec> specs;
  for (const auto& r : runs) specs.push_back(r.spec);
  const ScoredRuns scored = score_runs(specs, opts.eval);

  html out = "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>" + esc(opts.title) +
             "</title>\n" + kStyle + "</head>\n<body>\n<h1>" + esc(opts.title) + "</h1>\n" + settings(opts.eval);
  out += "<h2 id=\"comparison\">Cross-domain comparison</h2>\n";
  std::vector<CompareTable> tables;
  for (const auto m : opts.metrics) {
    tables.push_back(make_table(scored, m, opts.train_domains));
    out += render_table_html(tables.back());
  }
  out += "<h2 id=\"per-domain\">Per run and domain</h2>\n";
  for (std::size_t i = 0; i < scored.runs.size(); ++i) out += run_domain_table(i, scored.runs[i], scored.report(i));
  out += figures(scored, tables);
  if (!opts.reference.empty())
    out += gap_section(scored, opts.metrics.empty() ? TableMetric::kAde : opts.metrics.front(), opts.reference);
  if (opts.diagnostics) out += diagnostics(scored, opts.diagnose);
  out += "<h2 id=\"datasets\">Datasets</h2>\n";
  std::size_t di = 0;
  for (const auto& [name, ds] : scored.datasets) out += dataset_summary(di++, name, ds);
  out += "<h2 id=\"runs\">Runs</h2>\n";
  for (std::size_t i = 0; i < runs.size(); ++i) out += run_summary(i, runs[i]);
  out += "</body>\n</html>\n";
  return out;
}

}  // namespace dgkit::metrics
