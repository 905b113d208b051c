// dgalign map without PCL: options, the dataset-level run (one map target, a fit per sequence,
// the refusal decision), corrected frames and the record stored with the pose set.
#include <cmath>
#include <nlohmann/json.hpp>

#include "dgkit/align/map.hpp"
#include "dgkit/core/error.hpp"
#include "dgkit/core/geodesy.hpp"
#include "dgkit/core/pose.hpp"
#include "dgkit/core/text.hpp"
#include "dgkit/map/graph.hpp"

namespace dgkit::align {

std::string MapAlignOptions::check() const {
  const auto bad = [](const char* field, double v, const char* rule) {
    return std::string(field) + " = " + text::format_double(v) + ": " + rule;
  };
  if (!(max_corr_m > 0 && max_corr_m <= 1000)) return bad("max_corr_m", max_corr_m, "must be in (0, 1000] m");
  if (!(window_m == 0 || (window_m >= 10 && window_m <= 1e6)))
    return bad("window_m", window_m, "must be 0 (per sequence) or in [10, 1e6] m");
  if (!(sample_m >= 0.05 && sample_m <= 10)) return bad("sample_m", sample_m, "must be in [0.05, 10] m");
  if (!(track_step_m >= 0 && track_step_m <= 100)) return bad("track_step_m", track_step_m, "must be in [0, 100] m");
  if (!(heading_weight >= 0 && heading_weight <= 1000))
    return bad("heading_weight", heading_weight, "must be in [0, 1000] m");
  if (max_iterations < 1 || max_iterations > 10000)
    return "max_iterations = " + std::to_string(max_iterations) + ": must be in [1, 10000]";
  if (!(min_inliers >= 0 && min_inliers <= 1)) return bad("min_inliers", min_inliers, "must be in [0, 1]");
  if (!(max_shift_m > 0)) return bad("max_shift_m", max_shift_m, "must be > 0 m");
  if (!(max_rot_deg > 0 && max_rot_deg <= 180)) return bad("max_rot_deg", max_rot_deg, "must be in (0, 180] deg");
  if (!(min_gain_m >= 0)) return bad("min_gain_m", min_gain_m, "must be >= 0 m");
  return {};
}

MapAlignReport align_to_map(const Dataset& ds, const map::RoadGraph& g, const MapAlignOptions& o) {
  MapAlignReport rep;
  std::vector<Eigen::Vector3d> everything;
  for (const auto& seq : ds.sequences)
    for (const auto& f : seq.frames) everything.push_back(f.p);
  if (everything.empty()) throw DataError((ds.root / kFramesName).string(), 0, "the dataset has no frames");
  Eigen::Vector2d lo, hi;
  map_box(everything, o, lo, hi);
  const MapTarget target(g, o, lo, hi);
  rep.map_points = target.points();
  rep.map_segments = target.segments();

  bool any_gain = false;
  for (const auto& seq : ds.sequences) {
    std::vector<Eigen::Vector3d> p;
    std::vector<double> yaw;
    for (const auto& f : seq.frames) {
      p.push_back(f.p);
      yaw.push_back(f.yaw);
    }
    rep.names.push_back(seq.info.name);
    rep.fits.push_back(fit_track(target, p, yaw, o));
    const TrackFit& fit = rep.fits.back();
    if (!fit.refusal.empty() && rep.status.empty()) {
      rep.status = "refused";
      rep.message = "sequence '" + seq.info.name + "': " + fit.refusal;
    }
    if (!fit.gain_below_min) any_gain = true;
  }
  if (!rep.status.empty()) return rep;
  if (!any_gain) {
    rep.status = "already aligned";
    rep.message = "the mean distance to the nearest road improves by less than min_gain_m = " +
                  text::format_double(o.min_gain_m) + " m on every sequence: nothing to correct, no pose set written";
    return rep;
  }
  rep.status = "aligned";
  const LocalFrame frame(ds.manifest.frame, ds.manifest.origin);
  rep.corrected = ds.sequences;
  for (std::size_t k = 0; k < rep.corrected.size(); ++k) {
    const TrackFit& fit = rep.fits[k];
    if (fit.gain_below_min) continue;  // nothing worth correcting: the original poses stay
    for (std::size_t i = 0; i < rep.corrected[k].frames.size(); ++i) {
      Frame& f = rep.corrected[k].frames[i];
      const Eigen::Quaterniond& dq = fit.rotations[i];
      f.p = fit.positions[i];
      const Eigen::Vector3d rpy = rpy_from_quat(dq * quat_from_rpy(f.roll, f.pitch, f.yaw));
      f.roll = rpy.x();
      f.pitch = rpy.y();
      f.yaw = rpy.z();
      f.v = dq * f.v;
      f.speed = f.v.norm();
      f.geo = frame.reverse(f.p);
    }
  }
  return rep;
}

namespace {

nlohmann::json transform_json(const Transform& t) {
  nlohmann::json rows = nlohmann::json::array();
  const Eigen::Matrix4d m = t.matrix();
  for (int i = 0; i < 4; ++i) rows.push_back({m(i, 0), m(i, 1), m(i, 2), m(i, 3)});
  return rows;
}

nlohmann::json stats_json(const DistanceStats& s) {
  return {{"n", s.n}, {"mean", s.mean}, {"median", s.median}, {"p95", s.p95}, {"max", s.max}, {"inliers", s.inliers}};
}

nlohmann::json window_json(const WindowFit& w) {
  const double yaw = std::atan2(w.transform.rotation(1, 0), w.transform.rotation(0, 0));
  return {{"first_index", w.first},
          {"last_index", w.last},
          {"s_from_m", w.s_from},
          {"s_to_m", w.s_to},
          {"transform", transform_json(w.transform)},
          {"yaw_deg", yaw * 180.0 / M_PI},
          {"converged", w.converged},
          {"iterations", w.iterations},
          {"fitness_m2", w.fitness},
          {"fallback", w.fallback},
          {"note", w.note}};
}

}  // namespace

nlohmann::json options_json(const MapAlignOptions& o) {
  return {{"mode", std::string(kMapModeNames.name(o.mode))},
          {"lanes", std::string(kLaneModeNames.name(o.lanes))},
          {"max_corr_m", o.max_corr_m},
          {"window_m", o.window_m},
          {"sample_m", o.sample_m},
          {"track_step_m", o.track_step_m},
          {"heading_weight", o.heading_weight},
          {"max_iterations", o.max_iterations},
          {"min_inliers", o.min_inliers},
          {"max_shift_m", o.max_shift_m},
          {"max_rot_deg", o.max_rot_deg},
          {"min_gain_m", o.min_gain_m}};
}

nlohmann::json report_json(const MapAlignReport& r) {
  nlohmann::json seqs = nlohmann::json::array();
  for (std::size_t k = 0; k < r.fits.size(); ++k) {
    const TrackFit& f = r.fits[k];
    nlohmann::json windows = nlohmann::json::array();
    for (const auto& w : f.windows) windows.push_back(window_json(w));
    seqs.push_back({{"name", r.names[k]},
                    {"fit", window_json(f.sequence)},
                    {"windows", windows},
                    {"before", stats_json(f.before)},
                    {"after", stats_json(f.after)},
                    {"max_shift_m", f.max_shift_m},
                    {"max_rot_deg", f.rot_deg},
                    {"gain_below_min", f.gain_below_min},
                    {"refusal", f.refusal}});
  }
  return {{"status", r.status},
          {"message", r.message},
          {"map_points", r.map_points},
          {"map_segments", r.map_segments},
          {"sequences", seqs}};
}

std::string map_details_json(const MapAlignReport& r, const MapAlignOptions& o, const std::string& map_file,
                             const std::string& map_sha256) {
  nlohmann::json j = report_json(r);
  j["options"] = options_json(o);
  j["map"] = {{"file", map_file}, {"sha256", map_sha256}};
  return j.dump();
}

}  // namespace dgkit::align
