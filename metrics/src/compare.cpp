#include "dgkit/metrics/compare.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "dgkit/core/error.hpp"
#include "dgkit/core/text.hpp"

namespace dgkit::metrics {

namespace {

const std::map<std::string, std::string>& metric_titles() {
  static const std::map<std::string, std::string> titles{
      {"ade", "ADE [m]"},         {"fde", "FDE [m]"},           {"long_err", "longitudinal error [m]"},
      {"lat_err", "lateral error [m]"}, {"minade", "minADE_k [m]"}, {"minfde", "minFDE_k [m]"},
      {"miss_rate", "miss rate"}, {"brier_minfde", "brier-minFDE [m]"}};
  return titles;
}

std::string num(double v, int digits = 3) {
  if (!std::isfinite(v)) return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

std::string cell_text(const CompareCell& c) {
  std::string s = num(c.value);
  if (std::isfinite(c.ci.lo)) s += " [" + num(c.ci.lo) + ", " + num(c.ci.hi) + "]";
  return s;
}

std::string latex_escape(const std::string& s) {
  std::string out;
  for (char ch : s) {
    if (ch == '_' || ch == '&' || ch == '%' || ch == '#' || ch == '$') out += '\\';
    out += ch;
  }
  return out;
}

}  // namespace

std::string html_escape(const std::string& s) {
  std::string out;
  for (char ch : s) {
    switch (ch) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += ch;
    }
  }
  return out;
}

RunSpec parse_run_spec(const std::string& spec) {
  const auto parts = text::split(spec, ',');
  if (parts.size() != 3 || parts[0].empty() || parts[1].empty() || parts[2].empty())
    throw UsageError("run '" + spec + "': expected METHOD,DATASET,PREDICTIONS.csv");
  return {std::string(parts[0]), std::string(parts[1]), std::string(parts[2])};
}

bool is_table_metric(const std::string& metric) { return metric_titles().contains(metric); }

double metric_value(const Metrics& m, const std::string& metric) {
  if (metric == "ade") return m.ade;
  if (metric == "fde") return m.fde;
  if (metric == "long_err") return m.long_err;
  if (metric == "lat_err") return m.lat_err;
  if (metric == "minade") return m.minade;
  if (metric == "minfde") return m.minfde;
  if (metric == "miss_rate") return m.miss_rate;
  if (metric == "brier_minfde") return m.brier_minfde;
  return Metrics::kNaN;
}

Interval metric_ci(const Metrics& m, const std::string& metric) {
  if (metric == "ade") return m.ade_ci;
  if (metric == "fde") return m.fde_ci;
  if (metric == "minade") return m.minade_ci;
  if (metric == "minfde") return m.minfde_ci;
  return {};
}

std::string CompareTable::best(const std::string& domain) const {
  std::string who;
  double v = INFINITY;
  for (const auto& m : methods) {
    const auto it = cells.find({m, domain});
    if (it != cells.end() && std::isfinite(it->second.value) && it->second.value < v) {
      v = it->second.value;
      who = m;
    }
  }
  return who;
}

ScoredRuns score_runs(const std::vector<RunSpec>& runs, const EvalOptions& opts_in) {
  if (runs.empty()) throw UsageError("give at least one run METHOD,DATASET,PREDICTIONS.csv");
  EvalOptions opts = opts_in;
  opts.by = GroupBy::kEnv;
  ScoredRuns out;
  for (const auto& r : runs) {
    auto it = out.datasets.find(r.dataset);
    if (it == out.datasets.end()) {
      ReadOptions ro;
      ro.verify_checksums = false;
      ro.check_images = false;
      it = out.datasets.emplace(r.dataset, read_dataset(r.dataset, ro)).first;
    }
    out.reports.push_back(evaluate(it->second, read_predictions(r.predictions), opts));
    out.runs.push_back(r);
  }
  return out;
}

CompareTable make_table(const ScoredRuns& scored, const std::string& metric,
                        const std::set<std::string>& train_domains) {
  if (!is_table_metric(metric))
    throw UsageError("--metric: '" + metric +
                     "' is not one of ade, fde, long_err, lat_err, minade, minfde, miss_rate, brier_minfde");
  CompareTable t;
  t.metric = metric;
  t.train_domains = train_domains;
  std::set<std::string> domains;
  for (std::size_t i = 0; i < scored.runs.size(); ++i) {
    const RunSpec& r = scored.runs[i];
    if (std::find(t.methods.begin(), t.methods.end(), r.method) == t.methods.end())
      t.methods.push_back(r.method);
    for (const auto& [env, m] : scored.reports[i].groups) {
      if (!t.cells.emplace(std::make_pair(r.method, env),
                           CompareCell{metric_value(m, metric), metric_ci(m, metric), m.scored})
               .second)
        throw UsageError("compare: method '" + r.method + "' has two runs on domain '" + env + "'");
      domains.insert(env);
    }
  }
  t.domains.assign(domains.begin(), domains.end());
  return t;
}

CompareTable compare_runs(const std::vector<RunSpec>& runs, const EvalOptions& opts,
                          const std::string& metric, const std::set<std::string>& train_domains) {
  if (!is_table_metric(metric))
    throw UsageError("--metric: '" + metric +
                     "' is not one of ade, fde, long_err, lat_err, minade, minfde, miss_rate, brier_minfde");
  if (runs.empty()) throw UsageError("compare: give at least one run METHOD,DATASET,PREDICTIONS.csv");
  return make_table(score_runs(runs, opts), metric, train_domains);
}

std::string render_table(const CompareTable& t, const std::string& format) {
  const std::string title = metric_titles().at(t.metric);
  const auto get = [&](const std::string& m, const std::string& d) -> const CompareCell* {
    const auto it = t.cells.find({m, d});
    return it == t.cells.end() ? nullptr : &it->second;
  };
  std::map<std::string, std::string> best;
  for (const auto& d : t.domains) best[d] = t.best(d);
  std::string out;
  if (format == "json") {
    nlohmann::ordered_json cells = nlohmann::ordered_json::object();
    for (const auto& m : t.methods) {
      nlohmann::ordered_json row = nlohmann::ordered_json::object();
      for (const auto& d : t.domains)
        if (const auto* c = get(m, d)) {
          nlohmann::ordered_json jc{{"value", std::isfinite(c->value) ? nlohmann::ordered_json(c->value) : nullptr},
                                    {"scored", c->scored}, {"best", best[d] == m}};
          if (std::isfinite(c->ci.lo)) jc["ci95"] = {c->ci.lo, c->ci.hi};
          row[d] = std::move(jc);
        }
      cells[m] = std::move(row);
    }
    const nlohmann::ordered_json j{{"metric", t.metric}, {"methods", t.methods}, {"domains", t.domains},
                                   {"train_domains", t.train_domains}, {"cells", cells}};
    return j.dump(2) + "\n";
  }
  if (format == "csv") {
    out = "method,domain,metric,value,ci_lo,ci_hi,scored,train_domain,best\n";
    for (const auto& m : t.methods)
      for (const auto& d : t.domains)
        if (const auto* c = get(m, d))
          out += m + "," + d + "," + t.metric + "," +
                 (std::isfinite(c->value) ? text::format_double(c->value) : "") + "," +
                 (std::isfinite(c->ci.lo) ? text::format_double(c->ci.lo) : "") + "," +
                 (std::isfinite(c->ci.hi) ? text::format_double(c->ci.hi) : "") + "," +
                 std::to_string(c->scored) + "," + (t.train_domains.contains(d) ? "1" : "0") + "," +
                 (best[d] == m ? "1" : "0") + "\n";
    return out;
  }
  if (format == "md") {
    out = "| method |";
    for (const auto& d : t.domains) out += " " + d + (t.train_domains.contains(d) ? " (train)" : "") + " |";
    out += "\n|---|";
    for (std::size_t i = 0; i < t.domains.size(); ++i) out += "---:|";
    out += "\n";
    for (const auto& m : t.methods) {
      out += "| " + m + " |";
      for (const auto& d : t.domains) {
        const auto* c = get(m, d);
        const std::string s = c ? cell_text(*c) : "–";
        out += " " + (best[d] == m ? "**" + s + "**" : s) + " |";
      }
      out += "\n";
    }
    out += "\n" + title + ", lower is better; **bold**: best per column; (train): training domain.\n";
    return out;
  }
  if (format == "html") {
    out = "<table class=\"compare\" id=\"compare-" + html_escape(t.metric) + "\">\n<caption>" +
          html_escape(title) + ", lower is better; <b>bold</b>: best per column; &dagger;: training domain</caption>\n"
          "<thead><tr><th>method</th>";
    for (const auto& d : t.domains)
      out += "<th>" + html_escape(d) + (t.train_domains.contains(d) ? "&dagger;" : "") + "</th>";
    out += "</tr></thead>\n<tbody>\n";
    for (const auto& m : t.methods) {
      out += "<tr><th>" + html_escape(m) + "</th>";
      for (const auto& d : t.domains) {
        const auto* c = get(m, d);
        const std::string s = c ? html_escape(cell_text(*c)) : "&ndash;";
        out += std::string("<td") + (best[d] == m ? " class=\"best\"" : "") +
               (c ? " data-value=\"" + (std::isfinite(c->value) ? text::format_double(c->value) : std::string()) + "\"" : "") +
               ">" + (best[d] == m ? "<b>" + s + "</b>" : s) + "</td>";
      }
      out += "</tr>\n";
    }
    out += "</tbody>\n</table>\n";
    return out;
  }
  if (format == "latex") {
    out = "% " + title + ", lower is better; bold: best per column; dagger: training domain\n";
    out += "\\begin{tabular}{l" + std::string(t.domains.size(), 'c') + "}\n\\toprule\nMethod";
    for (const auto& d : t.domains)
      out += " & " + latex_escape(d) + (t.train_domains.contains(d) ? "$^\\dagger$" : "");
    out += " \\\\\n\\midrule\n";
    for (const auto& m : t.methods) {
      out += latex_escape(m);
      for (const auto& d : t.domains) {
        const auto* c = get(m, d);
        std::string s = c ? num(c->value) : "--";
        if (c && std::isfinite(c->ci.lo)) s += " {\\scriptsize [" + num(c->ci.lo) + ", " + num(c->ci.hi) + "]}";
        out += " & " + (best[d] == m ? "\\textbf{" + s + "}" : s);
      }
      out += " \\\\\n";
    }
    out += "\\bottomrule\n\\end{tabular}\n";
    return out;
  }
  // text
  std::size_t w0 = 6;
  for (const auto& m : t.methods) w0 = std::max(w0, m.size());
  std::vector<std::size_t> w;
  for (const auto& d : t.domains) {
    std::size_t wd = d.size() + (t.train_domains.contains(d) ? 1 : 0);
    for (const auto& m : t.methods)
      if (const auto* c = get(m, d)) wd = std::max(wd, cell_text(*c).size() + 1);
    w.push_back(wd);
  }
  out = title + " — lower is better; * best per column; + training domain\n\n";
  const auto pad = [](const std::string& s, std::size_t n) { return s + std::string(n > s.size() ? n - s.size() : 0, ' '); };
  out += pad("method", w0);
  for (std::size_t i = 0; i < t.domains.size(); ++i)
    out += "  " + pad(t.domains[i] + (t.train_domains.contains(t.domains[i]) ? "+" : ""), w[i]);
  out += "\n";
  for (const auto& m : t.methods) {
    out += pad(m, w0);
    for (std::size_t i = 0; i < t.domains.size(); ++i) {
      const auto* c = get(m, t.domains[i]);
      out += "  " + pad(c ? cell_text(*c) + (best[t.domains[i]] == m ? "*" : "") : "-", w[i]);
    }
    out += "\n";
  }
  return out;
}

}  // namespace dgkit::metrics
