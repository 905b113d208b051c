// render_diagnostics(): diagnostics as text, JSON, CSV or the report's HTML table.
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "diagnose_stages.hpp"
#include "dgkit/core/error.hpp"
#include "dgkit/core/text.hpp"
#include "dgkit/metrics/compare.hpp"

namespace dgkit::metrics {

namespace detail {

namespace {

nlohmann::ordered_json num(double v) {
  return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr);
}

nlohmann::ordered_json dist_json(const Distribution& d) {
  return {{"n", d.n},          {"mean", num(d.mean)}, {"p5", num(d.p5)}, {"p50", num(d.p50)},
          {"p95", num(d.p95)}, {"bin", d.bin},        {"hist", d.hist}};
}

nlohmann::ordered_json domain_json(const DomainDiagnostics& d) {
  return {{"sequences", d.sequences},
          {"frames", d.frames},
          {"speed_mps", dist_json(d.speed)},
          {"curvature_per_m", dist_json(d.curvature)},
          {"curvature_skipped", d.curvature_skipped},
          {"turns", d.turns},
          {"images", d.images},
          {"brightness_mean", num(d.brightness_mean)},
          {"brightness_std", num(d.brightness_std)},
          {"contrast_rms_mean", num(d.contrast_mean)},
          {"routemap_crops", d.crops},
          {"routemap_occupancy_mean", num(d.occupancy_mean)}};
}

// "l / r / s / u" turn shares in percent with `digits` decimals, separated by sep and suffix.
std::string turn_shares(const DomainDiagnostics& d, int digits, const std::string& unit, const std::string& sep) {
  std::string s;
  for (const auto& c : kTurnClasses.names())
    s += (s.empty() ? "" : sep) + diag_number(100 * turn_share(d, c), digits) + unit;
  return s;
}

std::string html_row(const DomainDiagnostics& d) {
  const auto f3 = [](double v, int digits = 3) { return diag_number(v, digits); };
  return "<tr id=\"diag-" + html_escape(d.env) + "\"><th>" + html_escape(d.env) + "</th><td>" +
         std::to_string(d.sequences) + "</td><td>" + std::to_string(d.frames) + "</td><td>" + f3(d.speed.mean, 2) +
         "</td><td>" + f3(d.speed.p5, 2) + " / " + f3(d.speed.p50, 2) + " / " + f3(d.speed.p95, 2) + "</td><td>" +
         f3(d.curvature.mean, 4) + "</td><td>" + f3(d.curvature.p50, 4) + " / " + f3(d.curvature.p95, 4) + "</td><td>" +
         turn_shares(d, 1, "%", " / ") + "</td><td>" + std::to_string(d.images) + "</td><td>" + f3(d.brightness_mean) +
         " (" + f3(d.brightness_std) + ")</td><td>" + f3(d.contrast_mean) + "</td><td>" +
         (d.crops > 0 ? f3(d.occupancy_mean) : std::string("no crops")) + "</td></tr>\n";
}

std::string text_row(const DomainDiagnostics& d) {
  const auto f3 = [](double v, int digits = 3) { return diag_number(v, digits); };
  const std::string sp = f3(d.speed.mean, 2) + " [" + f3(d.speed.p5, 2) + "," + f3(d.speed.p95, 2) + "]";
  const std::string cv = f3(d.curvature.mean, 4) + " " + f3(d.curvature.p95, 4);
  const std::string tu = turn_shares(d, 0, "", "/");
  const std::string br = f3(d.brightness_mean) + " (" + f3(d.brightness_std) + ")";
  char buf[512];
  std::snprintf(buf, sizeof buf, "%-14s %6lld %8lld %22s %18s %22s %7lld %14s %8s %9s\n", d.env.c_str(),
                static_cast<long long>(d.sequences), static_cast<long long>(d.frames), sp.c_str(), cv.c_str(),
                tu.c_str(), static_cast<long long>(d.images), br.c_str(), f3(d.contrast_mean).c_str(),
                d.crops > 0 ? f3(d.occupancy_mean).c_str() : "-");
  return buf;
}

}  // namespace

std::string diag_number(double v, int digits) {
  if (!std::isfinite(v)) return "-";
  char b[32];
  std::snprintf(b, sizeof b, "%.*f", digits, v);
  return b;
}

std::string diagnostics_json(const Diagnostics& dg) {
  nlohmann::ordered_json doms = nlohmann::ordered_json::object();
  for (const auto& d : dg.domains) doms[d.env] = domain_json(d);
  const auto& o = dg.options;
  const nlohmann::ordered_json j{{"datasets", dg.datasets},
                                 {"options",
                                  {{"points", o.future.points},
                                   {"horizon_s", o.future.horizon_s},
                                   {"max_gap_s", o.future.max_gap_s},
                                   {"turn_threshold_rad", o.turn_threshold_rad},
                                   {"image_every", o.image_every},
                                   {"min_path_m", o.min_path_m},
                                   {"routemaps", o.routemaps}}},
                                 {"domains", doms}};
  return j.dump(2) + "\n";
}

std::string diagnostics_csv(const Diagnostics& dg) {
  std::string out =
      "env,sequences,frames,speed_mean,speed_p5,speed_p50,speed_p95,curvature_n,curvature_mean,curvature_p50,"
      "curvature_p95,left,right,straight,unknown,images,brightness_mean,brightness_std,contrast_rms_mean,"
      "routemap_crops,routemap_occupancy_mean\n";
  const auto f = [](double v) { return std::isfinite(v) ? text::format_double(v) : std::string(); };
  for (const auto& d : dg.domains) {
    out += d.env + "," + std::to_string(d.sequences) + "," + std::to_string(d.frames) + "," + f(d.speed.mean) + "," +
           f(d.speed.p5) + "," + f(d.speed.p50) + "," + f(d.speed.p95) + "," + std::to_string(d.curvature.n) + "," +
           f(d.curvature.mean) + "," + f(d.curvature.p50) + "," + f(d.curvature.p95) + ",";
    for (const auto& c : kTurnClasses.names()) out += std::to_string(d.turns.at(c)) + ",";
    out += std::to_string(d.images) + "," + f(d.brightness_mean) + "," + f(d.brightness_std) + "," +
           f(d.contrast_mean) + "," + std::to_string(d.crops) + "," + f(d.occupancy_mean) + "\n";
  }
  return out;
}

std::string diagnostics_html(const Diagnostics& dg) {
  std::string out =
      "<table class=\"diagnostics\" id=\"diagnostics\">\n<caption>Domain-shift diagnostics per environment</caption>\n"
      "<thead><tr><th>env</th><th>sequences</th><th>frames</th><th>speed mean [m/s]</th><th>speed p5 / p50 / p95</th>"
      "<th>|curvature| mean [1/m]</th><th>|curvature| p50 / p95</th><th>left / right / straight / unknown</th>"
      "<th>images</th><th>brightness mean (std)</th><th>RMS contrast</th><th>route-map occupancy</th></tr></thead>\n"
      "<tbody>\n";
  for (const auto& d : dg.domains) out += html_row(d);
  out += "</tbody>\n</table>\n";
  return out;
}

std::string diagnostics_text(const Diagnostics& dg) {
  std::string out = "dgeval diagnose: " + std::to_string(dg.domains.size()) + " domain(s)\n";
  char buf[512];
  std::snprintf(buf, sizeof buf, "%-14s %6s %8s %22s %18s %22s %7s %14s %8s %9s\n", "env", "seqs", "frames",
                "speed m/s mean [p5,p95]", "|k| 1/m mean p95", "turn L/R/S/? %", "images", "bright (std)", "contrast",
                "occupancy");
  out += buf;
  for (const auto& d : dg.domains) out += text_row(d);
  return out;
}

}  // namespace detail

std::string render_diagnostics(const Diagnostics& d, DiagnosticsFormat format) {
  switch (format) {
    case DiagnosticsFormat::kJson: return detail::diagnostics_json(d);
    case DiagnosticsFormat::kCsv: return detail::diagnostics_csv(d);
    case DiagnosticsFormat::kText: break;
  }
  return detail::diagnostics_text(d);
}

std::string render_diagnostics_html(const Diagnostics& d) { return detail::diagnostics_html(d); }

std::string render_diagnostics(const Diagnostics& d, const std::string& format) {
  if (format == "html") return render_diagnostics_html(d);
  DiagnosticsFormat f;
  if (!kDiagnosticsFormats.parse(format, f))
    throw OptionError("format", format, "expected " + kDiagnosticsFormats.choices() + " or html");
  return render_diagnostics(d, f);
}

}  // namespace dgkit::metrics
