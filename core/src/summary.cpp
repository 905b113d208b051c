#include "dgkit/core/summary.hpp"

#include <algorithm>
#include <cstdio>
#include <limits>
#include <nlohmann/json.hpp>

namespace dgkit {

DatasetSummary summarize(const Dataset& ds) {
  DatasetSummary out;
  out.source_kind = ds.manifest.source_kind;
  out.frame = std::string(to_string(ds.manifest.frame));
  double smin = std::numeric_limits<double>::infinity(), smax = 0.0;
  for (const auto& seq : ds.sequences) {
    SequenceSummary s;
    s.name = seq.info.name;
    s.env = seq.info.env;
    s.frames = static_cast<std::int64_t>(seq.frames.size());
    if (!seq.frames.empty()) {
      s.duration_s = static_cast<double>(seq.frames.back().t_ns - seq.frames.front().t_ns) * 1e-9;
      s.speed_min = std::numeric_limits<double>::infinity();
      double sum = 0.0;
      for (std::size_t i = 0; i < seq.frames.size(); ++i) {
        const Frame& f = seq.frames[i];
        if (i) s.distance_m += (f.p - seq.frames[i - 1].p).norm();
        s.speed_min = std::min(s.speed_min, f.speed);
        s.speed_max = std::max(s.speed_max, f.speed);
        sum += f.speed;
      }
      s.speed_mean = sum / static_cast<double>(seq.frames.size());
      smin = std::min(smin, s.speed_min);
      smax = std::max(smax, s.speed_max);
    }
    out.frames += s.frames;
    out.duration_s += s.duration_s;
    out.distance_m += s.distance_m;
    out.frames_by_env[s.env] += s.frames;
    out.sequences.push_back(s);
  }
  out.speed_min = out.frames ? smin : 0.0;
  out.speed_max = smax;
  for (const auto& q : ds.manifest.qa) ++out.qa_by_kind[q.kind];
  return out;
}

std::string summary_text(const DatasetSummary& s) {
  std::string out;
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "source %s, frame %s\n%zu sequence(s), %lld frames, %.1f s, %.1f m, speed %.2f..%.2f m/s\n",
                s.source_kind.c_str(), s.frame.c_str(), s.sequences.size(), static_cast<long long>(s.frames),
                s.duration_s, s.distance_m, s.speed_min, s.speed_max);
  out += buf;
  out += "environments:";
  for (const auto& [env, n] : s.frames_by_env) out += " " + env + " (" + std::to_string(n) + " frames)";
  out +=
      "\n\nsequence                                  env              frames  duration_s  distance_m  speed_min  "
      "speed_max\n";
  for (const auto& q : s.sequences) {
    std::snprintf(buf, sizeof buf, "%-41s %-16s %6lld %11.2f %11.2f %10.2f %10.2f\n", q.name.c_str(), q.env.c_str(),
                  static_cast<long long>(q.frames), q.duration_s, q.distance_m, q.speed_min, q.speed_max);
    out += buf;
  }
  out += "\nQA findings:";
  if (s.qa_by_kind.empty()) out += " none";
  for (const auto& [k, n] : s.qa_by_kind) out += " " + k + "=" + std::to_string(n);
  out += "\n";
  return out;
}

std::string summary_json(const DatasetSummary& s) {
  nlohmann::json seqs = nlohmann::json::array();
  for (const auto& q : s.sequences)
    seqs.push_back({{"name", q.name},
                    {"env", q.env},
                    {"frames", q.frames},
                    {"duration_s", q.duration_s},
                    {"distance_m", q.distance_m},
                    {"speed_min", q.speed_min},
                    {"speed_max", q.speed_max},
                    {"speed_mean", q.speed_mean}});
  const nlohmann::json j{{"source_kind", s.source_kind}, {"frame", s.frame},
                         {"frames", s.frames},           {"duration_s", s.duration_s},
                         {"distance_m", s.distance_m},   {"speed_min", s.speed_min},
                         {"speed_max", s.speed_max},     {"frames_by_env", s.frames_by_env},
                         {"qa_by_kind", s.qa_by_kind},   {"sequences", seqs}};
  return j.dump(2) + "\n";
}

}  // namespace dgkit
