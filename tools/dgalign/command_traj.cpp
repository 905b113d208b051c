#include "command_traj.hpp"

#include <cmath>
#include <cstdio>
#include <memory>

#include "../common/cli.hpp"
#include "dgkit/core/error.hpp"
#include "dgkit/core/text.hpp"
#include "dgkit/metrics/plot.hpp"

namespace dgkit::tools::dgalign {

namespace {

nlohmann::ordered_json stats_json(const align::Stats& s) {
  return {{"rmse", s.rmse}, {"mean", s.mean}, {"median", s.median}, {"std", s.std}, {"min", s.min},
          {"max", s.max},   {"n", s.n}};
}

std::string fmt(double v) {
  if (std::abs(v) < 5e-7) v = 0.0;  // no "-0.000000"
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6f", v);
  return buf;
}

std::string stats_line(const char* what, const align::Stats& s) {
  char buf[256];
  std::snprintf(buf, sizeof buf, "%-22s %11s %11s %11s %11s %11s %11s\n", what, fmt(s.rmse).c_str(),
                fmt(s.mean).c_str(), fmt(s.median).c_str(), fmt(s.std).c_str(), fmt(s.min).c_str(), fmt(s.max).c_str());
  return buf;
}

std::string delta_str(const align::RpeOptions& o) {
  return text::format_double(o.delta) + (o.unit == align::DeltaUnit::kFrames ? " frames" : " m") +
         (o.unit == align::DeltaUnit::kMetres ? (o.pairs_from_reference ? " of reference path" : " of estimate path")
                                              : "") +
         (o.all_pairs ? ", all pairs" : "");
}

nlohmann::ordered_json options_json(const TrajArgs& a) {
  const auto& o = a.opts;
  return {{"ref", a.ref.path},
          {"est", a.est.path},
          {"dof", std::string(align::kDofNames.name(o.dof))},
          {"n_align", o.n_align},
          {"t_max_diff_s", o.assoc.t_max_diff_s},
          {"t_offset_s", o.assoc.t_offset_s},
          {"delta", o.rpe.delta},
          {"delta_unit", o.rpe.unit == align::DeltaUnit::kFrames ? "frames" : "m"},
          {"all_pairs", o.rpe.all_pairs},
          {"pairs_from", o.rpe.pairs_from_reference ? "reference" : "estimate"},
          {"delta_tol", o.rpe.rel_delta_tol}};
}

// The --plot figure: top-down view of the reference and the aligned estimate (equal aspect),
// above the translation APE against the distance travelled along the reference.
void write_plot(const TrajArgs& a, const align::Trajectory& ref, const align::Trajectory& est,
                const align::TrajReport& r) {
  namespace plot = metrics::plot;
  const align::Association& as = r.association;
  plot::Series sr{"reference", {}, {}, {}, {}, true, false, 0};
  plot::Series se{
      "estimate, aligned (" + std::string(align::kDofNames.name(a.opts.dof)) + ")", {}, {}, {}, {}, true, false, 1};
  plot::Series err{"APE translation", {}, {}, {}, {}, true, false, 1};
  double along = 0;
  for (std::size_t i = 0; i < as.size(); ++i) {
    const Eigen::Vector3d& p = ref.poses[as.ref[i]].p;
    const Eigen::Vector3d q = r.transform.apply(est.poses[as.est[i]]).p;
    if (i > 0) along += (p - ref.poses[as.ref[i - 1]].p).norm();
    sr.x.push_back(p.x());
    sr.y.push_back(p.y());
    se.x.push_back(q.x());
    se.y.push_back(q.y());
    err.x.push_back(along);
    err.y.push_back(r.ape.trans[i]);
  }
  plot::Chart top;
  top.title = "dgalign traj: " + est.source + " onto " + ref.source;
  top.xlabel = "x (m, east)";
  top.ylabel = "y (m, north)";
  top.series = {sr, se};
  top.equal_aspect = true;
  top.y_from_zero = false;
  top.height = 640;
  plot::Chart bottom;
  bottom.title = "APE translation along the reference (rmse " + fmt(r.ape.trans_stats.rmse) + " m)";
  bottom.xlabel = "distance along the reference (m)";
  bottom.ylabel = "APE (m)";
  bottom.series = {err};
  bottom.height = 320;
  plot::write_png(a.plot, plot::render_charts({top, bottom}));
}

// A KITTI pose file without its timestamps: the library names its field (times), this side's flag.
align::Trajectory read_side(const align::SourceSpec& s, const std::string& times_flag) {
  try {
    return align::read_trajectory(s);
  } catch (const OptionError& e) {
    if (e.field() != "times") throw;
    throw UsageError(times_flag + e.rest());
  }
}

void run_traj(const TrajArgs& a) {
  throw_if_invalid(a.opts.check());
  const align::Trajectory ref = read_side(a.ref, "--ref-times");
  const align::Trajectory est = read_side(a.est, "--est-times");
  const align::TrajReport r = align::evaluate(ref, est, a.opts);
  emit(a.output, render_traj(a, r));
  if (!a.plot.empty()) write_plot(a, ref, est, r);
}

void add_source(CLI::App* c, const std::string& which, align::SourceSpec* s, const std::string& what) {
  c->add_option("--" + which, s->path, what + ": TUM or KITTI pose file, or dgkit dataset DIR[:SEQUENCE]")->required();
  c->add_option("--" + which + "-times", s->times, "timestamps of a KITTI " + which + " pose file");
  add_enum(c, "--" + which + "-format", s->format, align::kPoseFormatNames,
           "pose file format: auto (8 columns TUM, 12 KITTI), tum or kitti");
}

}  // namespace

std::string render_traj(const TrajArgs& a, const align::TrajReport& r) {
  const auto& o = a.opts;
  const Eigen::Matrix4d m = r.transform.matrix();
  if (a.format == Format::kJson) {
    const auto rows = [](const auto& mat) {
      nlohmann::ordered_json j = nlohmann::ordered_json::array();
      for (Eigen::Index i = 0; i < mat.rows(); ++i) {
        nlohmann::ordered_json row = nlohmann::ordered_json::array();
        for (Eigen::Index k = 0; k < mat.cols(); ++k) row.push_back(mat(i, k));
        j.push_back(std::move(row));
      }
      return j;
    };
    nlohmann::ordered_json j;
    j["dof"] = std::string(align::kDofNames.name(o.dof));
    j["transform"] = rows(m);
    j["rotation"] = rows(r.transform.rotation);
    j["scale"] = r.transform.scale;
    j["pairs"] = r.pairs;
    j["aligned_on"] = r.aligned_on;
    j["ref_poses"] = r.ref_poses;
    j["est_poses"] = r.est_poses;
    j["max_abs_dt_s"] = r.max_abs_dt_s;
    j["ape"] = {{"trans", stats_json(r.ape.trans_stats)}, {"rot_deg", stats_json(r.ape.rot_stats)}};
    j["rpe"] = {{"trans", stats_json(r.rpe.trans_stats)}, {"rot_deg", stats_json(r.rpe.rot_stats)}};
    j["provenance"] = provenance(options_json(a));
    return j.dump(2) + "\n";
  }
  std::string out = "dgalign traj: " + a.est.path + " onto " + a.ref.path + "\n";
  out += "pairs: " + std::to_string(r.pairs) + " (reference " + std::to_string(r.ref_poses) + " poses, estimate " +
         std::to_string(r.est_poses) + "; |dt| <= " + text::format_double(o.assoc.t_max_diff_s) + " s, offset " +
         text::format_double(o.assoc.t_offset_s) + " s, max |dt| " + text::format_double(r.max_abs_dt_s) + " s)\n";
  out += "alignment: " + std::string(align::kDofNames.name(o.dof)) + " on " + std::to_string(r.aligned_on) + " pairs\n";
  out += "scale: " + fmt(r.transform.scale) + "\n";
  out += "transform (estimate -> reference):\n";
  for (int i = 0; i < 4; ++i) {
    char buf[128];
    std::snprintf(buf, sizeof buf, "  %12s %12s %12s %12s\n", fmt(m(i, 0)).c_str(), fmt(m(i, 1)).c_str(),
                  fmt(m(i, 2)).c_str(), fmt(m(i, 3)).c_str());
    out += buf;
  }
  char head[256];
  std::snprintf(head, sizeof head, "%-22s %11s %11s %11s %11s %11s %11s\n", "", "rmse", "mean", "median", "std", "min",
                "max");
  out += head;
  out += stats_line("APE trans (m)", r.ape.trans_stats);
  out += stats_line("APE rot (deg)", r.ape.rot_stats);
  out += stats_line("RPE trans (m)", r.rpe.trans_stats);
  out += stats_line("RPE rot (deg)", r.rpe.rot_stats);
  out += "RPE over " + delta_str(o.rpe) + ": " + std::to_string(r.rpe.trans_stats.n) + " pairs\n";
  return out;
}

void add_traj(CLI::App& app) {
  auto a = std::make_shared<TrajArgs>();
  CLI::App* c = app.add_subcommand("traj", "align an estimated trajectory onto a reference; APE and RPE");
  add_source(c, "ref", &a->ref, "reference");
  add_source(c, "est", &a->est, "estimate");
  add_field(c, "--t-max-diff", a->opts.assoc.t_max_diff_s, "assoc.t_max_diff_s",
            "largest time difference of an associated pair (s)")
      ->capture_default_str();
  add_field(c, "--t-offset", a->opts.assoc.t_offset_s, "assoc.t_offset_s",
            "added to the estimate's times before association (s)")
      ->capture_default_str();
  add_enum(c, "--dof", a->opts.dof, align::kDofNames,
           "alignment: se3, sim3 (with scale), yaw (4-DoF: about z + translation) or origin (first poses)");
  add_field(c, "--n-align", a->opts.n_align, "n_align", "align on the first N associated poses only (0: all)")
      ->capture_default_str();
  add_field(c, "--delta", a->opts.rpe.delta, "rpe.delta", "RPE step, in --delta-unit")->capture_default_str();
  add_enum(c, "--delta-unit", a->opts.rpe.unit, align::kDeltaUnitNames,
           "RPE step unit: f (frames) or m (metres of path; also frames, metres)");
  c->add_flag("--all-pairs", a->opts.rpe.all_pairs, "RPE from every pose, not consecutive segments");
  c->add_flag("--pairs-from-reference", a->opts.rpe.pairs_from_reference,
              "--delta-unit m: measure the path on the reference, not on the estimate (evo's --pairs_from_reference)");
  add_field(c, "--delta-tol", a->opts.rpe.rel_delta_tol, "rpe.rel_delta_tol",
            "--delta-unit m --all-pairs: keep a pair when its path is within this share of --delta (evo's --delta_tol)")
      ->capture_default_str();
  add_format(c, a->format, {Format::kText, Format::kJson});
  c->add_option("-o,--output", a->output, "write the report here instead of stdout");
  c->add_option("--plot", a->plot, "also write a PNG: both trajectories (top down) and the APE along the path")
      ->check([](const std::string& v) {
        return v.size() > 4 && v.substr(v.size() - 4) == ".png" ? std::string() : std::string("must end in .png");
      });
  c->callback([a] { run_traj(*a); });
}

}  // namespace dgkit::tools::dgalign
