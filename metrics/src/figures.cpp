#include "dgkit/metrics/figures.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "dgkit/core/error.hpp"
#include "dgkit/core/fs.hpp"
#include "dgkit/core/text.hpp"

namespace fs = std::filesystem;

namespace dgkit::metrics {

namespace {

std::string f(double v) { return std::isfinite(v) ? text::format_double(v) : std::string(); }

const std::map<std::string, std::string>& titles() {
  static const std::map<std::string, std::string> t{
      {"ade", "ADE [m]"},           {"fde", "FDE [m]"},         {"long_err", "longitudinal error [m]"},
      {"lat_err", "lateral error [m]"}, {"minade", "minADE_k [m]"}, {"minfde", "minFDE_k [m]"},
      {"miss_rate", "miss rate"},   {"brier_minfde", "brier-minFDE [m]"}};
  return t;
}

plot::Image to_image(const cv::Mat& m) {
  plot::Image img;
  if (m.empty()) return img;
  cv::Mat bgr = m;
  if (m.channels() == 1) cv::cvtColor(m, bgr, cv::COLOR_GRAY2BGR);
  else if (m.channels() == 4) cv::cvtColor(m, bgr, cv::COLOR_BGRA2BGR);
  if (bgr.depth() != CV_8U) bgr.convertTo(bgr, CV_8U);
  img.width = bgr.cols;
  img.height = bgr.rows;
  img.bgr.resize(static_cast<std::size_t>(img.width) * img.height * 3);
  for (int v = 0; v < bgr.rows; ++v)
    std::copy(bgr.ptr<std::uint8_t>(v), bgr.ptr<std::uint8_t>(v) + img.width * 3,
              img.bgr.begin() + static_cast<std::ptrdiff_t>(v) * img.width * 3);
  return img;
}

}  // namespace

Figure horizon_figure(const ScoredRuns& runs, bool by_domain) {
  // (method, domain) -> per query time sums.
  std::vector<std::pair<std::string, std::string>> order;
  std::map<std::pair<std::string, std::string>, std::pair<std::vector<double>, std::vector<std::int64_t>>> acc;
  std::vector<double> qt;
  for (std::size_t i = 0; i < runs.runs.size(); ++i) {
    const auto& rep = runs.reports[i];
    const auto add = [&](const std::string& domain, const Metrics& m) {
      const auto key = std::make_pair(runs.runs[i].method, domain);
      auto [it, fresh] = acc.try_emplace(key);
      if (fresh) {
        order.push_back(key);
        it->second.first.assign(m.horizon_t.size(), 0.0);
        it->second.second.assign(m.horizon_t.size(), 0);
      }
      if (qt.empty()) qt = m.horizon_t;
      for (std::size_t k = 0; k < m.horizon_t.size() && k < it->second.first.size(); ++k)
        if (m.horizon_n[k] > 0) {
          it->second.first[k] += m.horizon_err[k] * static_cast<double>(m.horizon_n[k]);
          it->second.second[k] += m.horizon_n[k];
        }
    };
    if (by_domain) {
      for (const auto& [env, m] : rep.groups) add(env, m);
    } else {
      add("", rep.all);
    }
  }
  plot::Chart c;
  c.title = "Error against horizon (most probable mode)";
  c.xlabel = "prediction horizon t [s]";
  c.ylabel = "mean L2 error [m]";
  Figure fig;
  fig.csv = "method,domain,t,err,n\n";
  for (const auto& key : order) {
    const auto& [sum, n] = acc.at(key);
    plot::Series s;
    s.label = key.second.empty() ? key.first : key.first + " (" + key.second + ")";
    for (std::size_t k = 0; k < qt.size() && k < sum.size(); ++k) {
      const double e = n[k] > 0 ? sum[k] / static_cast<double>(n[k]) : Metrics::kNaN;
      s.x.push_back(qt[k]);
      s.y.push_back(e);
      fig.csv += key.first + "," + key.second + "," + f(qt[k]) + "," + f(e) + "," + std::to_string(n[k]) + "\n";
    }
    c.series.push_back(std::move(s));
  }
  fig.png = plot::render_chart(c);
  return fig;
}

Figure domain_figure(const CompareTable& t) {
  plot::Chart c;
  c.bars = true;
  c.categories = t.domains;
  for (auto& d : c.categories)
    if (t.train_domains.contains(d)) d += " (train)";
  const auto it = titles().find(t.metric);
  const std::string title = it == titles().end() ? t.metric : it->second;
  bool any_ci = false;
  for (const auto& [key, cell] : t.cells) any_ci = any_ci || std::isfinite(cell.ci.lo);
  c.title = title + " per domain" + (any_ci ? " (95 % bootstrap intervals)" : "");
  c.xlabel = "test domain (environment)";
  c.ylabel = title;
  Figure fig;
  fig.csv = "method,domain,metric,value,ci_lo,ci_hi,scored\n";
  for (const auto& m : t.methods) {
    plot::Series s;
    s.label = m;
    for (std::size_t i = 0; i < t.domains.size(); ++i) {
      const auto ct = t.cells.find({m, t.domains[i]});
      s.x.push_back(static_cast<double>(i));
      if (ct == t.cells.end()) {
        s.y.push_back(Metrics::kNaN);
        s.lo.push_back(Metrics::kNaN);
        s.hi.push_back(Metrics::kNaN);
        continue;
      }
      s.y.push_back(ct->second.value);
      s.lo.push_back(ct->second.ci.lo);
      s.hi.push_back(ct->second.ci.hi);
      fig.csv += m + "," + t.domains[i] + "," + t.metric + "," + f(ct->second.value) + "," + f(ct->second.ci.lo) +
                 "," + f(ct->second.ci.hi) + "," + std::to_string(ct->second.scored) + "\n";
    }
    c.series.push_back(std::move(s));
  }
  fig.png = plot::render_chart(c);
  return fig;
}

Figure diagnostics_figure(const Diagnostics& d, const std::string& which) {
  plot::Chart c;
  Figure fig;
  if (which == "turns") {
    static const char* const kClasses[] = {"left", "right", "straight", "unknown"};
    c.bars = true;
    c.categories.assign(std::begin(kClasses), std::end(kClasses));
    c.title = "Turn classes per domain";
    c.xlabel = "turn class of the ground-truth future";
    c.ylabel = "share of frames";
    fig.csv = "env,class,share\n";
    for (const auto& dom : d.domains) {
      plot::Series s;
      s.label = dom.env;
      for (std::size_t i = 0; i < 4; ++i) {
        const auto it = dom.turns.find(kClasses[i]);
        const double sh = dom.frames > 0 && it != dom.turns.end()
                              ? static_cast<double>(it->second) / static_cast<double>(dom.frames) : 0.0;
        s.x.push_back(static_cast<double>(i));
        s.y.push_back(sh);
        fig.csv += dom.env + "," + kClasses[i] + "," + f(sh) + "\n";
      }
      c.series.push_back(std::move(s));
    }
  } else if (which == "speed" || which == "curvature") {
    const bool speed = which == "speed";
    c.title = speed ? "Speed per domain" : "|Curvature| of the ground-truth future per domain";
    c.xlabel = speed ? "speed [m/s] (bin centre)" : "|curvature| [1/m] (bin centre)";
    c.ylabel = "share of frames";
    fig.csv = "env,bin_lo,bin_hi,share\n";
    for (const auto& dom : d.domains) {
      const Distribution& dist = speed ? dom.speed : dom.curvature;
      plot::Series s;
      s.label = dom.env;
      for (std::size_t k = 0; k < dist.hist.size(); ++k) {
        const double lo = static_cast<double>(k) * dist.bin, sh = static_cast<double>(dist.hist[k]) / static_cast<double>(dist.n);
        s.x.push_back(lo + dist.bin / 2);
        s.y.push_back(sh);
        fig.csv += dom.env + "," + f(lo) + "," + f(lo + dist.bin) + "," + f(sh) + "\n";
      }
      c.series.push_back(std::move(s));
    }
  } else {
    throw UsageError("diagnostics figure: expected speed, curvature or turns, got '" + which + "'");
  }
  fig.png = plot::render_chart(c);
  return fig;
}

Figure overlay_figure(const OverlayRequest& r) {
  const Dataset& ds = *r.dataset;
  const Sequence* seq = ds.find(r.sequence);
  if (!seq) throw UsageError("--sequence: '" + r.sequence + "' is not in " + ds.root.string());
  if (r.index < 0 || r.index >= static_cast<std::int64_t>(seq->frames.size()))
    throw UsageError("--index: frame " + std::to_string(r.index) + " is not in sequence '" + r.sequence + "' (" +
                     std::to_string(seq->frames.size()) + " frames)");
  const Frame& fr = seq->frames[static_cast<std::size_t>(r.index)];
  plot::Overlay o;
  o.title = r.sequence + " frame " + std::to_string(r.index) + " (" + seq->info.env + ")";
  if (!fr.image.empty()) {
    const fs::path p = ds.image_path(*seq, fr);
    cv::Mat m = cv::imread(p.string(), cv::IMREAD_COLOR);
    if (m.empty()) throw DataError(p.string(), 0, "cannot read the camera image");
    o.camera = to_image(m);
  }
  // Route-map crop and its geometry, when the dataset has the set.
  const fs::path set = ds.root / "routemaps" / r.routemaps;
  if (!r.routemaps.empty() && fs::exists(set / "index.csv")) {
    const fs::path meta = set / "routemaps.json";
    const auto j = nlohmann::json::parse(read_file(meta), nullptr, false);
    if (j.is_discarded() || !j.contains("crop") || !j["crop"].is_object())
      throw DataError(meta.string(), 0, "expected a JSON object with a 'crop' object");
    try {
      o.geometry.resolution_m_per_px = j["crop"].at("resolution_m_per_px").get<double>();
      o.geometry.ego_u = j["crop"].at("ego_u").get<double>();
      o.geometry.ego_v = j["crop"].at("ego_v").get<double>();
    } catch (const nlohmann::json::exception&) {
      throw DataError(meta.string(), 0, "crop: expected numbers resolution_m_per_px, ego_u, ego_v");
    }
    if (!(o.geometry.resolution_m_per_px > 0))
      throw DataError(meta.string(), 0, "crop.resolution_m_per_px: expected a positive number");
    const std::string body = read_file(set / "index.csv");
    std::string rel;
    text::for_each_line(body, [&](std::int64_t line, std::string_view l) {
      const auto fl = text::split(text::trim(l), ',');
      std::int64_t idx = -1;
      if (line > 1 && fl.size() == 3 && fl[0] == r.sequence && text::parse_int64(fl[1], idx) && idx == r.index)
        rel = std::string(fl[2]);
    });
    if (rel.empty() || !is_contained_relative_path(rel))
      throw DataError((set / "index.csv").string(), 0,
                      "no crop for frame " + std::to_string(r.index) + " of sequence '" + r.sequence + "'");
    cv::Mat m = cv::imread((ds.root / rel).string(), cv::IMREAD_COLOR);
    if (m.empty()) throw DataError((ds.root / rel).string(), 0, "cannot read the route-map crop");
    o.crop = to_image(m);
  }
  Figure fig;
  fig.csv = "source,mode,prob,t,x,y\n";
  const auto gt = future_of(*seq, static_cast<std::size_t>(r.index), query_times(r.future), r.future.max_gap_s);
  plot::Trajectory g{"ground truth", {}, {}, 7, false};
  for (const auto& p : gt)
    if (p.valid) {
      g.x.push_back(p.x);
      g.y.push_back(p.y);
      fig.csv += "ground_truth,0,1," + f(p.t) + "," + f(p.x) + "," + f(p.y) + "\n";
    }
  o.trajectories.push_back(std::move(g));
  for (std::size_t mi = 0; mi < r.methods.size(); ++mi) {
    const auto& [label, preds] = r.methods[mi];
    std::vector<const PredictionSample*> modes;
    for (const auto& s : preds->samples)
      if (s.sequence == r.sequence && s.index == r.index) modes.push_back(&s);
    if (modes.empty())
      throw DataError(preds->file, 0, "no prediction for frame " + std::to_string(r.index) + " of sequence '" +
                                          r.sequence + "'");
    const PredictionSample* best = modes.front();
    for (const auto* m : modes)
      if (m->prob > best->prob || (m->prob == best->prob && m->mode < best->mode)) best = m;
    for (const auto* m : modes) {
      plot::Trajectory t{label + (modes.size() > 1 ? " mode " + std::to_string(m->mode) : ""), {}, {},
                         static_cast<int>(mi), m != best};
      for (const auto& p : m->points) {
        t.x.push_back(p.x);
        t.y.push_back(p.y);
        fig.csv += label + "," + std::to_string(m->mode) + "," + f(m->prob) + "," + f(p.t) + "," + f(p.x) + "," +
                   f(p.y) + "\n";
      }
      o.trajectories.push_back(std::move(t));
    }
  }
  fig.png = plot::render_overlay(o);
  return fig;
}

void write_figure(const fs::path& png, const Figure& fig) {
  plot::write_png(png, fig.png);
  fs::path csv = png;
  csv.replace_extension(".csv");
  write_file_atomic(csv, fig.csv);
}

}  // namespace dgkit::metrics
