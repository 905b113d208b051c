#include "dgkit/metrics/ade_report.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>

#include "dgkit/core/text.hpp"
#include "dgkit/metrics/ade_json.hpp"

namespace dgkit::metrics {

namespace {

std::string or_empty(double v) { return std::isfinite(v) ? text::format_double(v) : std::string(); }

std::string table_header(bool multi, bool ci) {
  char buf[256];
  std::snprintf(buf, sizeof buf, "%-28s %8s %8s %8s %8s %8s %8s", "group", "ADE", "FDE", "long", "lat", "scored",
                "skipped");
  std::string out = buf;
  if (multi) {
    std::snprintf(buf, sizeof buf, " %8s %8s %8s %8s", "minADE", "minFDE", "miss", "brierFDE");
    out += buf;
  }
  if (ci) out += "  ADE 95% CI       FDE 95% CI";
  return out + "\n";
}

// The lines after the rows: the multi-modal conventions, skip reasons, frames without a prediction.
std::string table_notes(const EvalReport& r, const EvalOptions& eo) {
  std::string out;
  if (r.all.k > 1)
    out += "k = " + std::to_string(r.all.k) + " modes; minADE: " + to_string(eo.minade) +
           "; miss: " + to_string(eo.miss) + " > " + text::format_double(eo.miss_threshold_m) + " m\n";
  const std::string incomplete(kSkipReasons.name(SkipReason::kFutureIncomplete));
  for (const auto& [why, n] : r.all.skipped_by_reason)
    out += "skipped: " + std::to_string(n) + " " + why +
           (why == incomplete ? " (final point past the sequence end or in a gap)" : "") + "\n";
  if (r.frames_without_prediction > 0)
    out += "frames without a prediction: " + std::to_string(r.frames_without_prediction) + "\n";
  if (r.points_off_grid > 0)
    out += "not scored: " + std::to_string(r.points_off_grid) +
           " points at t = " + text::format_double(eo.future.horizon_s) + " s (off the paper grid)\n";
  if (eo.bootstrap > 0) out += interval_note(eo, r.all.ci_block_s) + "\n";
  if (r.by == GroupBy::kTag) out += tags_note(r.tags) + "\n";
  return out;
}

}  // namespace

std::string interval_note(const EvalOptions& eo, double block_s) {
  std::string out = "95% intervals: ";
  if (eo.interval == IntervalMethod::kIid) {
    out += "frames resampled one by one (iid), ";
  } else {
    out += "blocks of ";
    out += std::isfinite(block_s) ? ade_number(block_s) : std::string("-");
    out += eo.block_s > 0 ? " s within sequences (fixed)" : " s within sequences (the horizon or longer, automatic)";
    out += ", sequences as clusters, ";
  }
  out += std::to_string(eo.bootstrap);
  out += " resamples";
  return out;
}

std::string tags_note(const TagSummary& s) {
  std::string files;
  for (const auto& f : s.files) files += (files.empty() ? "" : ", ") + f;
  return "tags: " + std::to_string(s.matched) + " of " + std::to_string(s.rows) + " rows of " + files +
         " named a frame of the dataset (the others are ignored; frames no row names: " + kUntagged + ")";
}

std::string grid_text(const EvalOptions& eo) {
  std::string out = std::to_string(eo.future.points);
  if (eo.grid == Grid::kPaper) {
    out += " points from 0 to ";
    out += text::format_double(grid_times(eo.future, eo.grid).back());
    out += " s (paper grid)";
  } else {
    out += " points over ";
    out += text::format_double(eo.future.horizon_s);
    out += " s";
  }
  return out;
}

std::string ade_number(double v) {
  if (!std::isfinite(v)) return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f", v);
  return buf;
}

std::vector<std::pair<std::string, const Metrics*>> ade_rows(const EvalReport& r) {
  std::vector<std::pair<std::string, const Metrics*>> rows{{"all", &r.all}};
  for (const auto& [g, m] : r.groups) rows.emplace_back(to_string(r.by) + "=" + g, &m);
  return rows;
}

std::string ade_csv(const EvalReport& r, const EvalOptions& eo) {
  const auto f = or_empty;
  std::string out = "group,ade,fde,long_err,lat_err,scored,skipped,minade,minfde,miss_rate,brier_minfde,k";
  if (eo.bootstrap > 0) out += ",ade_lo,ade_hi,fde_lo,fde_hi,ci_block_s";
  out += "\n";
  for (const auto& [g, m] : ade_rows(r)) {
    out += g + "," + f(m->ade) + "," + f(m->fde) + "," + f(m->long_err) + "," + f(m->lat_err) + "," +
           std::to_string(m->scored) + "," + std::to_string(m->skipped) + "," + f(m->minade) + "," + f(m->minfde) +
           "," + f(m->miss_rate) + "," + f(m->brier_minfde) + "," + std::to_string(m->k);
    if (eo.bootstrap > 0)
      for (double v : {m->ade_ci.lo, m->ade_ci.hi, m->fde_ci.lo, m->fde_ci.hi, m->ci_block_s}) {
        out += ',';
        out += f(v);
      }
    out += "\n";
  }
  return out;
}

std::string ade_table_row(const std::string& group, const Metrics& m, bool multi, bool ci) {
  const auto n = ade_number;
  char buf[256];
  std::snprintf(buf, sizeof buf, "%-28s %8s %8s %8s %8s %8lld %8lld\n", group.c_str(), n(m.ade).c_str(),
                n(m.fde).c_str(), n(m.long_err).c_str(), n(m.lat_err).c_str(), static_cast<long long>(m.scored),
                static_cast<long long>(m.skipped));
  std::string out(buf, std::strlen(buf) - 1);
  if (multi) {
    std::snprintf(buf, sizeof buf, " %8s %8s %8s %8s", n(m.minade).c_str(), n(m.minfde).c_str(), n(m.miss_rate).c_str(),
                  n(m.brier_minfde).c_str());
    out += buf;
  }
  if (ci) {
    std::snprintf(buf, sizeof buf, "  [%s, %s]  [%s, %s]", n(m.ade_ci.lo).c_str(), n(m.ade_ci.hi).c_str(),
                  n(m.fde_ci.lo).c_str(), n(m.fde_ci.hi).c_str());
    out += buf;
  }
  return out;
}

std::string ade_table(const EvalReport& r, const EvalOptions& eo, const std::string& dataset,
                      const std::string& predictions) {
  std::string out = "dgeval ADE: " + predictions + " on " + dataset + "\n";
  out += "future: " + grid_text(eo) + "; mask: " + to_string(eo.mask) +
         (eo.mask == Mask::kValid ? " (mean over valid points)" : " (invalid points count as 0)") + "; metres\n\n";
  const bool multi = r.all.k > 1, ci = eo.bootstrap > 0;
  out += table_header(multi, ci);
  for (const auto& [g, m] : ade_rows(r)) out += ade_table_row(g, *m, multi, ci) + "\n";
  return out + table_notes(r, eo);
}

std::string render_ade(const EvalReport& r, const EvalOptions& eo, AdeFormat format, const std::string& dataset,
                       const std::string& predictions) {
  switch (format) {
    case AdeFormat::kJson: return ade_json(r, eo, dataset, predictions).dump(2) + "\n";
    case AdeFormat::kCsv: return ade_csv(r, eo);
    case AdeFormat::kTable: break;
  }
  return ade_table(r, eo, dataset, predictions);
}

}  // namespace dgkit::metrics
