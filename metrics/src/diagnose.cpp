#include "dgkit/metrics/diagnose.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <set>

#include "dgkit/core/error.hpp"
#include "dgkit/core/fs.hpp"
#include "dgkit/core/text.hpp"
#include "dgkit/metrics/ade.hpp"
#include "dgkit/metrics/compare.hpp"

namespace fs = std::filesystem;

namespace dgkit::metrics {

std::string DiagnoseOptions::check() const {
  if (std::string e = future.check(); !e.empty()) return e;
  if (!(turn_threshold_rad > 0.0) || !std::isfinite(turn_threshold_rad)) return "--turn-deg: expected a positive angle";
  if (image_every < 1) return "--image-every: expected a positive frame stride";
  if (!(speed_bin > 0.0) || !std::isfinite(speed_bin)) return "--speed-bin: expected a positive width (m/s)";
  if (!(curvature_bin > 0.0) || !std::isfinite(curvature_bin))
    return "--curvature-bin: expected a positive width (1/m)";
  if (!(min_path_m >= 0.0) || !std::isfinite(min_path_m)) return "--min-path: expected a distance >= 0 (m)";
  if (!routemaps.empty() && !text::is_safe_name(routemaps)) return "--routemaps: '" + routemaps + "' is not a set name";
  return {};
}

Distribution describe(std::vector<double> v, double bin) {
  Distribution d;
  d.bin = bin;
  d.n = static_cast<std::int64_t>(v.size());
  if (v.empty()) return d;
  std::sort(v.begin(), v.end());
  double s = 0;
  for (double x : v) s += x;
  d.mean = s / static_cast<double>(v.size());
  const auto at = [&](double q) {
    const double pos = q * static_cast<double>(v.size() - 1);
    const auto lo = static_cast<std::size_t>(std::floor(pos));
    const auto hi = std::min(lo + 1, v.size() - 1);
    return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
  };
  d.p5 = at(0.05);
  d.p50 = at(0.5);
  d.p95 = at(0.95);
  for (double x : v) {
    const auto k = static_cast<std::size_t>(std::max(0.0, std::floor(x / bin + 1e-9)));
    if (k >= 100000) continue;  // a bin width far too small for the data; keep the figures
    if (d.hist.size() <= k) d.hist.resize(k + 1, 0);
    ++d.hist[k];
  }
  return d;
}

double future_curvature(const std::vector<FuturePoint>& future, double min_path_m) {
  double len = 0, px = 0, py = 0, yaw = 0;
  bool any = false;
  double len_at_last = 0;
  for (const auto& p : future) {
    if (!p.valid) continue;
    len += std::hypot(p.x - px, p.y - py);
    px = p.x;
    py = p.y;
    yaw = p.yaw;
    len_at_last = len;
    any = true;
  }
  if (!any || len_at_last < min_path_m || len_at_last <= 0) return Distribution::kNaN;
  return std::abs(yaw) / len_at_last;
}

namespace {

struct Acc {
  std::set<std::string> sequences;
  std::int64_t frames = 0;
  std::vector<double> speed, curvature, brightness, contrast, occupancy;
  std::int64_t curvature_skipped = 0;
  std::map<std::string, std::int64_t> turns{{"left", 0}, {"right", 0}, {"straight", 0}, {"unknown", 0}};
};

// sequence -> index -> image path (relative to the dataset) of a route-map set, if present.
std::map<std::string, std::map<std::int64_t, std::string>> read_crop_index(const Dataset& ds, const std::string& name) {
  std::map<std::string, std::map<std::int64_t, std::string>> out;
  if (name.empty()) return out;
  const fs::path file = ds.root / "routemaps" / name / "index.csv";
  if (!fs::exists(file)) return out;
  const std::string body = read_file(file);
  text::for_each_line(body, [&](std::int64_t line, std::string_view l) {
    if (line == 1) {
      if (text::trim(l) != "sequence,index,image")
        throw DataError(file.string(), line, "expected the header 'sequence,index,image'");
      return;
    }
    if (text::trim(l).empty()) return;
    const auto f = text::split(text::trim(l), ',');
    std::int64_t idx = 0;
    if (f.size() != 3) throw DataError(file.string(), line, "expected 3 fields, found " + std::to_string(f.size()));
    if (!text::parse_int64(f[1], idx)) throw DataError(file.string(), line, "index: expected an integer, got '" + std::string(f[1]) + "'");
    if (!is_contained_relative_path(f[2]))
      throw DataError(file.string(), line, "image: expected a path inside the dataset, got '" + std::string(f[2]) + "'");
    out[std::string(f[0])][idx] = std::string(f[2]);
  });
  return out;
}

cv::Mat read_image(const fs::path& p, int flags) {
  if (!fs::is_regular_file(p)) throw DataError(p.string(), 0, "image missing");
  cv::Mat m = cv::imread(p.string(), flags);
  if (m.empty()) throw DataError(p.string(), 0, "cannot read the image (missing or not an image)");
  return m;
}

}  // namespace

Diagnostics diagnose(const std::vector<const Dataset*>& datasets, const DiagnoseOptions& opts) {
  if (std::string e = opts.check(); !e.empty()) throw UsageError(e);
  Diagnostics out;
  out.options = opts;
  std::map<std::string, Acc> acc;
  const std::vector<double> qt = query_times(opts.future);
  std::vector<FuturePoint> gt;
  for (const Dataset* ds : datasets) {
    out.datasets.push_back(ds->root.string());
    const auto crops = read_crop_index(*ds, opts.routemaps);
    for (const auto& seq : ds->sequences) {
      Acc& a = acc[seq.info.env];
      a.sequences.insert(ds->root.string() + "/" + seq.info.name);
      FutureSampler sampler(seq, opts.future.max_gap_s);
      const auto cit = crops.find(seq.info.name);
      for (std::size_t i = 0; i < seq.frames.size(); ++i) {
        const Frame& f = seq.frames[i];
        ++a.frames;
        a.speed.push_back(f.speed);
        sampler.sample(i, qt, gt);
        const double k = future_curvature(gt, opts.min_path_m);
        if (std::isfinite(k)) a.curvature.push_back(k);
        else ++a.curvature_skipped;
        ++a.turns[turn_class(gt, opts.turn_threshold_rad)];
        if (i % static_cast<std::size_t>(opts.image_every) != 0) continue;
        if (!f.image.empty()) {
          cv::Mat g = read_image(ds->image_path(seq, f), cv::IMREAD_GRAYSCALE);
          cv::Scalar mean, sd;  // on the 8-bit levels: exact sums, no rounding in a uniform image
          cv::meanStdDev(g, mean, sd);
          a.brightness.push_back(mean[0] / 255.0);
          a.contrast.push_back(sd[0] / 255.0);
        }
        if (cit != crops.end()) {
          const auto it = cit->second.find(f.index);
          if (it == cit->second.end())
            throw DataError((ds->root / "routemaps" / opts.routemaps / "index.csv").string(), 0,
                            "no crop for frame " + std::to_string(f.index) + " of sequence '" + seq.info.name + "'");
          cv::Mat c = read_image(ds->root / it->second, cv::IMREAD_COLOR);
          std::vector<cv::Mat> ch;
          cv::split(c, ch);
          a.occupancy.push_back(cv::mean(ch[2])[0] / 255.0);  // R: drivable road
        }
      }
    }
  }
  for (auto& [env, a] : acc) {
    DomainDiagnostics d;
    d.env = env;
    d.sequences = static_cast<std::int64_t>(a.sequences.size());
    d.frames = a.frames;
    d.speed = describe(a.speed, opts.speed_bin);
    d.curvature = describe(a.curvature, opts.curvature_bin);
    d.curvature_skipped = a.curvature_skipped;
    d.turns = a.turns;
    d.images = static_cast<std::int64_t>(a.brightness.size());
    if (!a.brightness.empty()) {
      const double n = static_cast<double>(a.brightness.size());
      double s = 0, c = 0;
      for (std::size_t i = 0; i < a.brightness.size(); ++i) s += a.brightness[i], c += a.contrast[i];
      d.brightness_mean = s / n;
      d.contrast_mean = c / n;
      double v = 0;
      for (double b : a.brightness) v += (b - d.brightness_mean) * (b - d.brightness_mean);
      d.brightness_std = std::sqrt(v / n);
    }
    d.crops = static_cast<std::int64_t>(a.occupancy.size());
    if (!a.occupancy.empty()) {
      double s = 0;
      for (double o : a.occupancy) s += o;
      d.occupancy_mean = s / static_cast<double>(a.occupancy.size());
    }
    out.domains.push_back(std::move(d));
  }
  return out;
}

namespace {

nlohmann::ordered_json num(double v) { return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr); }

nlohmann::ordered_json dist_json(const Distribution& d) {
  return {{"n", d.n}, {"mean", num(d.mean)}, {"p5", num(d.p5)}, {"p50", num(d.p50)}, {"p95", num(d.p95)},
          {"bin", d.bin}, {"hist", d.hist}};
}

std::string f3(double v, int digits = 3) {
  if (!std::isfinite(v)) return "-";
  char b[32];
  std::snprintf(b, sizeof b, "%.*f", digits, v);
  return b;
}

double share(const DomainDiagnostics& d, const std::string& k) {
  const auto it = d.turns.find(k);
  return d.frames > 0 && it != d.turns.end() ? static_cast<double>(it->second) / static_cast<double>(d.frames) : 0.0;
}

}  // namespace

std::string render_diagnostics(const Diagnostics& dg, const std::string& format) {
  if (format == "json") {
    nlohmann::ordered_json doms = nlohmann::ordered_json::object();
    for (const auto& d : dg.domains) {
      doms[d.env] = {{"sequences", d.sequences},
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
    const auto& o = dg.options;
    const nlohmann::ordered_json j{
        {"datasets", dg.datasets},
        {"options", {{"points", o.future.points}, {"horizon_s", o.future.horizon_s}, {"max_gap_s", o.future.max_gap_s},
                     {"turn_threshold_rad", o.turn_threshold_rad}, {"image_every", o.image_every},
                     {"min_path_m", o.min_path_m}, {"routemaps", o.routemaps}}},
        {"domains", doms}};
    return j.dump(2) + "\n";
  }
  if (format == "csv") {
    std::string out =
        "env,sequences,frames,speed_mean,speed_p5,speed_p50,speed_p95,curvature_n,curvature_mean,curvature_p50,"
        "curvature_p95,left,right,straight,unknown,images,brightness_mean,brightness_std,contrast_rms_mean,"
        "routemap_crops,routemap_occupancy_mean\n";
    const auto f = [](double v) { return std::isfinite(v) ? text::format_double(v) : std::string(); };
    for (const auto& d : dg.domains)
      out += d.env + "," + std::to_string(d.sequences) + "," + std::to_string(d.frames) + "," + f(d.speed.mean) + "," +
             f(d.speed.p5) + "," + f(d.speed.p50) + "," + f(d.speed.p95) + "," + std::to_string(d.curvature.n) + "," +
             f(d.curvature.mean) + "," + f(d.curvature.p50) + "," + f(d.curvature.p95) + "," +
             std::to_string(d.turns.at("left")) + "," + std::to_string(d.turns.at("right")) + "," +
             std::to_string(d.turns.at("straight")) + "," + std::to_string(d.turns.at("unknown")) + "," +
             std::to_string(d.images) + "," + f(d.brightness_mean) + "," + f(d.brightness_std) + "," +
             f(d.contrast_mean) + "," + std::to_string(d.crops) + "," + f(d.occupancy_mean) + "\n";
    return out;
  }
  if (format == "html") {
    std::string out =
        "<table class=\"diagnostics\" id=\"diagnostics\">\n<caption>Domain-shift diagnostics per environment</caption>\n"
        "<thead><tr><th>env</th><th>sequences</th><th>frames</th><th>speed mean [m/s]</th><th>speed p5 / p50 / p95</th>"
        "<th>|curvature| mean [1/m]</th><th>|curvature| p50 / p95</th><th>left / right / straight / unknown</th>"
        "<th>images</th><th>brightness mean (std)</th><th>RMS contrast</th><th>route-map occupancy</th></tr></thead>\n<tbody>\n";
    for (const auto& d : dg.domains) {
      out += "<tr id=\"diag-" + html_escape(d.env) + "\"><th>" + html_escape(d.env) + "</th><td>" +
             std::to_string(d.sequences) + "</td><td>" + std::to_string(d.frames) + "</td><td>" + f3(d.speed.mean, 2) +
             "</td><td>" + f3(d.speed.p5, 2) + " / " + f3(d.speed.p50, 2) + " / " + f3(d.speed.p95, 2) + "</td><td>" +
             f3(d.curvature.mean, 4) + "</td><td>" + f3(d.curvature.p50, 4) + " / " + f3(d.curvature.p95, 4) +
             "</td><td>" + f3(100 * share(d, "left"), 1) + "% / " + f3(100 * share(d, "right"), 1) + "% / " +
             f3(100 * share(d, "straight"), 1) + "% / " + f3(100 * share(d, "unknown"), 1) + "%</td><td>" +
             std::to_string(d.images) + "</td><td>" + f3(d.brightness_mean) + " (" + f3(d.brightness_std) + ")</td><td>" +
             f3(d.contrast_mean) + "</td><td>" + (d.crops > 0 ? f3(d.occupancy_mean) : std::string("no crops")) +
             "</td></tr>\n";
    }
    out += "</tbody>\n</table>\n";
    return out;
  }
  // text
  std::string out = "dgeval diagnose: " + std::to_string(dg.domains.size()) + " domain(s)\n";
  char buf[512];
  std::snprintf(buf, sizeof buf, "%-14s %6s %8s %22s %18s %22s %7s %14s %8s %9s\n", "env", "seqs", "frames",
                "speed m/s mean [p5,p95]", "|k| 1/m mean p95", "turn L/R/S/? %", "images", "bright (std)", "contrast",
                "occupancy");
  out += buf;
  for (const auto& d : dg.domains) {
    const std::string sp = f3(d.speed.mean, 2) + " [" + f3(d.speed.p5, 2) + "," + f3(d.speed.p95, 2) + "]";
    const std::string cv = f3(d.curvature.mean, 4) + " " + f3(d.curvature.p95, 4);
    const std::string tu = f3(100 * share(d, "left"), 0) + "/" + f3(100 * share(d, "right"), 0) + "/" +
                           f3(100 * share(d, "straight"), 0) + "/" + f3(100 * share(d, "unknown"), 0);
    const std::string br = f3(d.brightness_mean) + " (" + f3(d.brightness_std) + ")";
    std::snprintf(buf, sizeof buf, "%-14s %6lld %8lld %22s %18s %22s %7lld %14s %8s %9s\n", d.env.c_str(),
                  static_cast<long long>(d.sequences), static_cast<long long>(d.frames), sp.c_str(), cv.c_str(),
                  tu.c_str(), static_cast<long long>(d.images), br.c_str(), f3(d.contrast_mean).c_str(),
                  d.crops > 0 ? f3(d.occupancy_mean).c_str() : "-");
    out += buf;
  }
  return out;
}

}  // namespace dgkit::metrics
