#include "dgkit/metrics/ade.hpp"

#include <cmath>
#include <map>

#include "dgkit/core/error.hpp"
#include "dgkit/core/text.hpp"

namespace dgkit::metrics {

bool parse_group_by(const std::string& s, GroupBy& out) {
  if (s == "none" || s.empty()) out = GroupBy::kNone;
  else if (s == "env") out = GroupBy::kEnv;
  else if (s == "sequence") out = GroupBy::kSequence;
  else return false;
  return true;
}

std::string to_string(GroupBy g) {
  switch (g) {
    case GroupBy::kNone: return "none";
    case GroupBy::kEnv: return "env";
    case GroupBy::kSequence: return "sequence";
  }
  return "?";
}

std::string EvalOptions::check() const {
  if (std::string e = future.check(); !e.empty()) return e;
  if (!(t_tolerance_s > 0.0) || !std::isfinite(t_tolerance_s))
    return "--t-tolerance: expected a positive number of seconds";
  return {};
}

namespace {

struct Accum {
  double ade = 0, fde = 0, lon = 0, lat = 0;
  Metrics m;
  void add(double a, double f, double lo, double la) {
    ade += a;
    fde += f;
    lon += lo;
    lat += la;
    ++m.scored;
  }
  void skip(const std::string& why) {
    ++m.skipped;
    ++m.skipped_by_reason[why];
  }
  Metrics result() const {
    Metrics r = m;
    if (m.scored > 0) {
      const double n = static_cast<double>(m.scored);
      r.ade = ade / n;
      r.fde = fde / n;
      r.long_err = lon / n;
      r.lat_err = lat / n;
    }
    return r;
  }
};

}  // namespace

EvalReport evaluate(const Dataset& ds, const Predictions& preds, const EvalOptions& opts) {
  if (std::string e = opts.check(); !e.empty()) throw UsageError(e);
  const std::vector<double> qt = query_times(opts.future);

  // Most probable mode per frame (ties: the lowest mode number).
  std::map<std::pair<std::string, std::int64_t>, const PredictionSample*> best;
  for (const auto& s : preds.samples) {
    auto [it, inserted] = best.emplace(std::make_pair(s.sequence, s.index), &s);
    if (!inserted && (s.prob > it->second->prob ||
                      (s.prob == it->second->prob && s.mode < it->second->mode)))
      it->second = &s;
  }

  EvalReport rep;
  rep.by = opts.by;
  Accum all;
  std::map<std::string, Accum> groups;
  std::size_t predicted = 0;
  for (const auto& [key, s] : best) {
    const Sequence* seq = ds.find(s->sequence);
    const std::int64_t first_line = s->points.empty() ? 0 : s->points.front().line;
    if (!seq)
      throw DataError(preds.file, first_line, "sequence '" + s->sequence + "' is not in the dataset");
    if (s->index < 0 || s->index >= static_cast<std::int64_t>(seq->frames.size()))
      throw DataError(preds.file, first_line,
                      "frame " + std::to_string(s->index) + " is not in sequence '" + s->sequence +
                          "' (" + std::to_string(seq->frames.size()) + " frames)");
    ++predicted;
    // Match each predicted time to a query time.
    std::vector<double> times;
    for (const auto& p : s->points) {
      double match = -1;
      for (double q : qt)
        if (std::abs(q - p.t) <= opts.t_tolerance_s) match = q;
      if (match < 0)
        throw DataError(preds.file, p.line,
                        "t " + text::format_double(p.t) + " s matches no ground-truth query time (" +
                            std::to_string(opts.future.points) + " points over " +
                            text::format_double(opts.future.horizon_s) + " s, tolerance " +
                            text::format_double(opts.t_tolerance_s) + " s)");
      times.push_back(match);
    }
    const std::string group = opts.by == GroupBy::kEnv        ? seq->info.env
                              : opts.by == GroupBy::kSequence ? seq->info.name
                                                              : std::string();
    const auto gt = future_of(*seq, static_cast<std::size_t>(s->index), times, opts.future.max_gap_s);
    std::string why;
    if (!gt.back().valid) why = "future_incomplete";
    if (!why.empty()) {
      all.skip(why);
      if (opts.by != GroupBy::kNone) groups[group].skip(why);
      continue;
    }
    double sum = 0, lon = 0, lat = 0;
    int valid = 0;
    for (std::size_t k = 0; k < gt.size(); ++k) {
      if (!gt[k].valid) continue;
      const double ex = s->points[k].x - gt[k].x;
      const double ey = s->points[k].y - gt[k].y;
      sum += std::hypot(ex, ey);
      const LonLat ll = split_along_heading(ex, ey, gt[k].yaw);
      lon += std::abs(ll.lon);
      lat += std::abs(ll.lat);
      ++valid;
    }
    const double fde = std::hypot(s->points.back().x - gt.back().x, s->points.back().y - gt.back().y);
    const double n = valid;
    all.add(sum / n, fde, lon / n, lat / n);
    if (opts.by != GroupBy::kNone) groups[group].add(sum / n, fde, lon / n, lat / n);
    rep.points_per_sample_max =
        std::max(rep.points_per_sample_max, static_cast<std::int64_t>(s->points.size()));
  }
  rep.all = all.result();
  for (const auto& [g, a] : groups) rep.groups[g] = a.result();
  std::size_t frames = 0;
  for (const auto& seq : ds.sequences) frames += seq.frames.size();
  rep.frames_without_prediction = static_cast<std::int64_t>(frames - predicted);
  return rep;
}

Predictions predict_constant_velocity(const Dataset& ds, const FutureOptions& future) {
  const std::vector<double> qt = query_times(future);
  Predictions p;
  p.file = "<constant-velocity baseline>";
  for (const auto& seq : ds.sequences) {
    for (const auto& f : seq.frames) {
      const double c = std::cos(f.yaw), s = std::sin(f.yaw);
      const double vx = c * f.v.x() + s * f.v.y();
      const double vy = -s * f.v.x() + c * f.v.y();
      PredictionSample smp{seq.info.name, f.index, 0, 1.0, {}};
      for (double t : qt) smp.points.push_back({t, vx * t, vy * t, 0});
      p.samples.push_back(std::move(smp));
    }
  }
  return p;
}

}  // namespace dgkit::metrics
