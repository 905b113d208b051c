// The domain gap as CSV, as the report's HTML table and as a figure (gap.hpp, figures.hpp).
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "dgkit/core/text.hpp"
#include "dgkit/metrics/figures.hpp"
#include "dgkit/metrics/gap.hpp"

namespace dgkit::metrics {

namespace {

std::string f(double v) { return std::isfinite(v) ? text::format_double(v) : std::string(); }

std::string num(double v) {
  if (!std::isfinite(v)) return "&ndash;";
  char b[32];
  std::snprintf(b, sizeof b, "%.3f", v);
  return b;
}

std::string csv_diff(const GapTable& t, const std::string& method, const std::string& domain) {
  const auto d = t.diffs.find({method, domain});
  if (method == t.vs || d == t.diffs.end()) return ",,,,,,";
  const GapDiff& g = d->second;
  return t.vs + "," + f(g.value) + "," + f(g.ci.lo) + "," + f(g.ci.hi) + "," + std::to_string(g.frames) + "," +
         (g.paired ? "1" : "0") + "," + (std::isfinite(g.ci.lo) ? (g.excludes_zero() ? "1" : "0") : "");
}

// The domain labels of the figure: " (unpaired)" where every method's ratio there is unpaired,
// " (unpaired: A, B)" where some are.
std::vector<std::string> gap_categories(const GapTable& t) {
  std::vector<std::string> out;
  for (const auto& d : t.domains) {
    std::string unpaired;
    std::size_t n = 0, cells = 0;
    for (const auto& m : t.methods)
      if (const auto it = t.cells.find({m, d}); it != t.cells.end()) {
        ++cells;
        if (it->second.paired) continue;
        unpaired += (n++ ? ", " : "") + m;
      }
    out.push_back(n == 0 ? d : n == cells ? d + " (unpaired)" : d + " (unpaired: " + unpaired + ")");
  }
  return out;
}

std::string metric_caption(const std::string& metric) {
  TableMetric m;
  return kTableMetrics.parse(metric, m) ? metric_title(m) : metric;
}

// Bars per domain, a series per method, of value(method, domain) (NaN: no bar).
template <class Value>
plot::Chart gap_bars(const GapTable& t, const std::vector<std::string>& methods, Value value) {
  plot::Chart c;
  c.bars = true;
  c.categories = gap_categories(t);
  // Wide enough that the domains' names ("look-HeavyFogMorning (unpaired)") do not overlap.
  std::size_t longest = 0;
  for (const auto& name : c.categories) longest = std::max(longest, name.size());
  c.width = std::max(c.width, static_cast<int>(c.categories.size() * (7 * longest + 20)) + 300);
  c.xlabel = "test domain (reference: " + t.reference + ")";
  for (std::size_t mi = 0; mi < methods.size(); ++mi) {
    plot::Series s;
    s.label = methods[mi];
    for (std::size_t i = 0; i < t.domains.size(); ++i) {
      double v = Metrics::kNaN;
      Interval ci;
      value(methods[mi], t.domains[i], v, ci);
      s.x.push_back(static_cast<double>(i));
      s.y.push_back(v);
      s.lo.push_back(ci.lo);
      s.hi.push_back(ci.hi);
    }
    c.series.push_back(std::move(s));
  }
  return c;
}

}  // namespace

std::string gap_csv(const GapTable& t) {
  std::string out = "method,domain,reference,metric,ratio,ci_lo,ci_hi,paired,frames,seeds";
  if (!t.vs.empty()) out += ",vs,diff,diff_lo,diff_hi,diff_frames,diff_paired,diff_excludes_zero";
  out += "\n";
  for (const auto& m : t.methods)
    for (const auto& d : t.domains) {
      const auto it = t.cells.find({m, d});
      if (it == t.cells.end()) continue;
      const GapCell& c = it->second;
      out += m + "," + d + "," + t.reference + "," + t.metric + "," + f(c.ratio) + "," + f(c.ci.lo) + "," + f(c.ci.hi) +
             "," + (c.paired ? "1" : "0") + "," + std::to_string(c.frames) + "," + std::to_string(c.seeds);
      if (!t.vs.empty()) {
        out += ',';
        out += csv_diff(t, m, d);
      }
      out += "\n";
    }
  return out;
}

std::string gap_html(const GapTable& t) {
  std::string out = "<table class=\"gap\" id=\"gap-" + html_escape(t.metric) + "\">\n<caption>" +
                    html_escape(metric_caption(t.metric)) + " relative to " + html_escape(t.reference) +
                    " (domain / in-domain; &dagger; unpaired: other drives than the reference's)</caption>\n"
                    "<thead><tr><th>method</th>";
  for (const auto& d : t.domains) out += "<th>" + html_escape(d) + "</th>";
  out += "</tr></thead>\n<tbody>\n";
  for (const auto& m : t.methods) {
    out += "<tr><th>" + html_escape(m) + "</th>";
    for (const auto& d : t.domains) {
      const auto it = t.cells.find({m, d});
      if (it == t.cells.end()) {
        out += "<td>&ndash;</td>";
        continue;
      }
      const GapCell& c = it->second;
      out += "<td data-value=\"" + f(c.ratio) + "\" data-paired=\"" + (c.paired ? "1" : "0") + "\">" + num(c.ratio);
      if (std::isfinite(c.ci.lo)) out += " <span class=\"ci\">[" + num(c.ci.lo) + ", " + num(c.ci.hi) + "]</span>";
      out += std::string(c.paired ? "" : " &dagger;") + "</td>";
    }
    out += "</tr>\n";
  }
  out += "</tbody>\n</table>\n";
  if (!t.interval.empty()) out += "<p class=\"note\">" + html_escape(t.interval) + "</p>\n";
  return out;
}

Figure gap_figure(const GapTable& t) {
  const std::string title = metric_caption(t.metric);
  plot::Chart c = gap_bars(t, t.methods, [&](const std::string& m, const std::string& d, double& v, Interval& ci) {
    if (const auto it = t.cells.find({m, d}); it != t.cells.end()) v = it->second.ratio, ci = it->second.ci;
  });
  c.title = title + " relative to " + t.reference + " (95 % intervals, paired where the drives are)";
  c.ylabel = "domain / in-domain " + title;
  c.hlines = {1.0};
  std::vector<plot::Chart> charts{c};
  if (!t.vs.empty()) {
    std::vector<std::string> others;
    for (const auto& m : t.methods)
      if (m != t.vs) others.push_back(m);
    plot::Chart d = gap_bars(t, others, [&](const std::string& m, const std::string& dom, double& v, Interval& ci) {
      if (const auto it = t.diffs.find({m, dom}); it != t.diffs.end()) v = it->second.value, ci = it->second.ci;
    });
    for (auto& s : d.series) s.label += " - " + t.vs;
    for (std::size_t i = 0; i < d.series.size(); ++i)  // each method in its colour of the ratios
      d.series[i].colour =
          static_cast<int>(std::find(t.methods.begin(), t.methods.end(), others[i]) - t.methods.begin());
    d.title = "gap ratio minus " + t.vs + "'s (paired 95 % intervals)";
    d.ylabel = "difference of ratios (below 0: smaller gap)";
    d.hlines = {0.0};
    charts.push_back(std::move(d));
  }
  Figure fig;
  fig.png = plot::render_charts(charts);
  fig.csv = gap_csv(t);
  return fig;
}

}  // namespace dgkit::metrics
