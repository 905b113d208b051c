#include "command_map.hpp"

#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>

#include "../common/cli.hpp"
#include "dgkit/core/checksum.hpp"
#include "dgkit/core/error.hpp"
#include "dgkit/core/text.hpp"

namespace dgkit::tools::dgalign {

namespace {

nlohmann::json args_json(const AlignMapArgs& a) {
  nlohmann::json j = align::options_json(a.opts);
  j["dataset"] = a.dataset;
  j.update(map_args_json(a.map));
  j["name"] = a.name;
  j["dry_run"] = a.dry_run;
  return j;
}

std::string f3(double v) {
  if (std::abs(v) < 5e-4) v = 0.0;  // no "-0.000"
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f", v);
  return buf;
}

void run_map(const AlignMapArgs& a) {
  throw_if_invalid(a.opts.check());
  if (!text::is_safe_name(a.name))
    throw UsageError("--name: '" + a.name + "' is not a valid pose set name ([A-Za-z0-9_.+-]{1,128})");
  ReadOptions ro;
  ro.verify_checksums = false;  // the poses are what we need (frames.csv is still verified)
  ro.check_images = false;
  const Dataset ds = read_dataset(a.dataset, ro);
  if (!a.dry_run && ds.manifest.find_pose_set(a.name))
    throw UsageError("--name: the dataset already has a pose set '" + a.name +
                     "' (pose sets are never overwritten: choose another name)");
  const LocalFrame frame(ds.manifest.frame, ds.manifest.origin);
  const map::RoadGraph g = load_map("dgalign", a.map, frame);
  const align::MapAlignReport r = align::align_to_map(ds, g, a.opts);
  bool written = false;
  if (r.status == "aligned" && !a.dry_run) {
    nlohmann::json details = nlohmann::json::parse(align::map_details_json(
        r, a.opts, std::filesystem::path(a.map.map).filename().string(), sha256_file(a.map.map)));
    details["provenance"] = provenance(args_json(a));
    add_pose_set(a.dataset, a.name, "dgalign map", details.dump(), r.corrected);
    written = true;
  }
  emit("", render_map(a, r, written));
  if (r.status == "refused") throw DataError("refused, dataset unchanged: " + r.message);
}

}  // namespace

std::string render_map(const AlignMapArgs& a, const align::MapAlignReport& r, bool written) {
  const auto& o = a.opts;
  if (a.format == Format::kJson) {
    nlohmann::json j = align::report_json(r);
    j["written"] = written;
    j["pose_set"] = written ? nlohmann::json(a.name) : nlohmann::json(nullptr);
    j["provenance"] = provenance(args_json(a));
    return j.dump(2) + "\n";
  }
  std::string out = "dgalign map: " + a.dataset + " onto " + a.map.map + " (" +
                    std::string(align::kMapModeNames.name(o.mode)) + ", lanes " +
                    std::string(align::kLaneModeNames.name(o.lanes)) + ", max-corr " +
                    text::format_double(o.max_corr_m) + " m, " +
                    (o.window_m > 0 ? "windows of " + text::format_double(o.window_m) + " m" : "per sequence") + ")\n";
  out += "map: " + std::to_string(r.map_points) + " points sampled every " + text::format_double(o.sample_m) +
         " m along " + std::to_string(r.map_segments) + " segments\n";
  char buf[512];
  std::snprintf(buf, sizeof buf, "%-24s %7s %11s %10s %10s %9s %9s %8s %6s %8s\n", "sequence", "poses", "mean before",
                "p95 before", "mean after", "p95 after", "shift max", "rot deg", "iters", "windows");
  out += buf;
  for (std::size_t k = 0; k < r.fits.size(); ++k) {
    const auto& f = r.fits[k];
    std::size_t fallback = 0;
    for (const auto& w : f.windows) fallback += w.fallback ? 1 : 0;
    const std::string windows =
        f.windows.empty() ? "-" : std::to_string(f.windows.size() - fallback) + "/" + std::to_string(f.windows.size());
    std::snprintf(buf, sizeof buf, "%-24s %7zu %11s %10s %10s %9s %9s %8s %6d %8s\n", r.names[k].c_str(), f.before.n,
                  f3(f.before.mean).c_str(), f3(f.before.p95).c_str(), f3(f.after.mean).c_str(),
                  f3(f.after.p95).c_str(), f3(f.max_shift_m).c_str(), f3(f.rot_deg).c_str(), f.sequence.iterations,
                  windows.c_str());
    out += buf;
    if (!f.refusal.empty()) out += "  refused: " + f.refusal + "\n";
  }
  if (r.status == "aligned")
    out += written ? "status: aligned -> pose set '" + a.name + "' (" + kPosesDir + "/" + a.name + "/<sequence>.csv)\n"
                   : "status: aligned (dry run: nothing written)\n";
  else if (r.status == "already aligned")
    out += "status: already aligned: " + r.message + "\n";
  else
    out += "status: refused: " + r.message + "\n";
  return out;
}

void add_map(CLI::App& app) {
  auto a = std::make_shared<AlignMapArgs>();
  auto& o = a->opts;
  CLI::App* c = app.add_subcommand("map", "ICP of a dataset's trajectories onto OSM roads; a new pose set");
  c->add_option("--dataset", a->dataset, "dgkit dataset folder (the pose set is added to it)")->required();
  add_map_options(c, a->map);
  add_enum(c, "--mode", o.mode, align::kMapModeNames, "2d (x, y, yaw) or 3d (6 DoF onto the map plane z = 0)");
  add_enum(c, "--lanes", o.lanes, align::kLaneModeNames,
           "pull onto way centre lines, or lane centres for right- or left-hand traffic");
  add_field(c, "--max-corr", o.max_corr_m, "max_corr_m",
            "largest correspondence distance (m); a second pass uses a quarter")
      ->capture_default_str();
  add_field(c, "--window-m", o.window_m, "window_m",
            "one transform per window of this much path, blended (0: per sequence)")
      ->capture_default_str();
  add_field(c, "--sample-m", o.sample_m, "sample_m", "spacing of the map points (m)")->capture_default_str();
  add_field(c, "--track-step-m", o.track_step_m, "track_step_m", "ICP uses one pose per this much path (m)")
      ->capture_default_str();
  add_field(c, "--heading-weight", o.heading_weight, "heading_weight",
            "lanes right/left: metres one radian of heading costs")
      ->capture_default_str();
  add_field(c, "--max-iterations", o.max_iterations, "max_iterations", "ICP iterations per pass")
      ->capture_default_str();
  add_field(c, "--min-inliers", o.min_inliers, "min_inliers",
            "refuse unless this fraction of poses ends within --max-corr")
      ->capture_default_str();
  add_field(c, "--max-shift", o.max_shift_m, "max_shift_m", "refuse a correction moving any pose farther (m)")
      ->capture_default_str();
  add_field(c, "--max-rot", o.max_rot_deg, "max_rot_deg", "refuse a correction rotating more (deg)")
      ->capture_default_str();
  add_field(c, "--min-gain", o.min_gain_m, "min_gain_m",
            "below this gain of the mean distance on every sequence: nothing written (m)")
      ->capture_default_str();
  c->add_option("--name", a->name, "pose set name: DATASET/poses/NAME/")->capture_default_str();
  c->add_flag("--dry-run", a->dry_run, "report only, write nothing");
  add_format(c, a->format, {Format::kText, Format::kJson});
  c->callback([a] { run_map(*a); });
}

}  // namespace dgkit::tools::dgalign
