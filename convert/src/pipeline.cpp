#include "dgkit/convert/pipeline.hpp"

// convert(): the stages of stages.hpp in order, the output through staging.hpp; here also the
// options' check and the stream QA.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <nlohmann/json.hpp>

#include "dgkit/core/error.hpp"
#include "dgkit/core/text.hpp"
#include "stages.hpp"
#include "staging.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace dgkit::convert {

std::string ConvertOptions::check() const {
  const auto bad = [](const char* field, const std::string& value, const char* rule) {
    return std::string(field) + " = " + value + ": " + rule;
  };
  const auto num = [](double v) { return text::format_double(v); };
  if (images != "copy" && images != "reference")
    return bad("images", "'" + images + "'", "expected 'copy' or 'reference'");
  if (width < 8 || width > 8192) return bad("width", std::to_string(width), "expected 8..8192 pixels");
  if (height < 8 || height > 8192) return bad("height", std::to_string(height), "expected 8..8192 pixels");
  if (!(gap_factor > 1.0) || !std::isfinite(gap_factor))
    return bad("gap_factor", num(gap_factor), "expected a number > 1");
  if (!(pose_tolerance_s >= 0.0) || !std::isfinite(pose_tolerance_s))
    return bad("pose_tolerance_s", num(pose_tolerance_s), "expected a non-negative number of seconds");
  if (!(max_pose_gap_s > 0.0) || !std::isfinite(max_pose_gap_s))
    return bad("max_pose_gap_s", num(max_pose_gap_s), "expected a positive number of seconds");
  if (threads < 0) return bad("threads", std::to_string(threads), "expected 0 (all cores) or a positive count");
  if (origin && (std::abs(origin->lat) > 90 || std::abs(origin->lon) > 180 || !std::isfinite(origin->alt)))
    return bad("origin", num(origin->lat) + "," + num(origin->lon) + "," + num(origin->alt),
               "latitude/longitude out of range");
  return {};
}

std::vector<std::size_t> increasing_subset(const std::vector<std::int64_t>& t) {
  // run[i]: length of the longest strictly increasing run of stamps starting at i, from a
  // patience sort of the reversed, negated stamps (O(n log n)).
  const std::size_t n = t.size();
  std::vector<std::size_t> run(n);
  std::vector<std::int64_t> tails;  // tails[k]: largest stamp that starts a run of k + 1
  for (std::size_t i = n; i-- > 0;) {
    // A run of k + 1 can start at t[i] when some run of k starts above it.
    const auto pos =
        std::lower_bound(tails.begin(), tails.end(), t[i], [](std::int64_t a, std::int64_t b) { return a > b; });
    run[i] = static_cast<std::size_t>(pos - tails.begin()) + 1;
    if (pos == tails.end())
      tails.push_back(t[i]);
    else
      *pos = t[i];
  }
  // The earliest positions that still allow the longest run: a clean stream keeps every
  // record, and where two choices are equally long the earlier records are kept.
  std::vector<std::size_t> kept;
  std::size_t need = tails.size();
  for (std::size_t i = 0; i < n && need > 0; ++i) {
    if (run[i] != need || (!kept.empty() && t[i] <= t[kept.back()])) continue;
    kept.push_back(i);
    --need;
  }
  return kept;
}

std::vector<std::size_t> check_order(const std::vector<std::int64_t>& t, const std::vector<std::int64_t>& records,
                                     const std::string& sequence, const std::string& stream,
                                     std::vector<QaFinding>& qa) {
  // One bad stamp (a jump into the future or the past) drops only itself, not the rest of
  // the stream as a greedy "keep what is after the last kept" scan would.
  const std::vector<std::size_t> kept = increasing_subset(t);
  for (std::size_t k = 0, i = 0; i < t.size(); ++i) {
    if (k < kept.size() && kept[k] == i) {
      ++k;
      continue;
    }
    const bool has_prev = k > 0, has_next = k < kept.size();
    const std::int64_t prev = has_prev ? t[kept[k - 1]] : 0, next = has_next ? t[kept[k]] : 0;
    const bool dup = (has_prev && t[i] == prev) || (has_next && t[i] == next);
    std::string where;
    if (has_prev)
      where += "after record " + std::to_string(records[kept[k - 1]]) + " at " + std::to_string(prev) + " ns";
    if (has_prev && has_next) where += " and ";
    if (has_next) where += "before record " + std::to_string(records[kept[k]]) + " at " + std::to_string(next) + " ns";
    qa.push_back({sequence, dup ? "duplicate_time" : "non_monotonic_time", records[i],
                  stream + " record " + std::to_string(records[i]) + " at " + std::to_string(t[i]) +
                      " ns is out of order (" + where + "); dropped"});
  }
  return kept;
}

std::vector<std::size_t> check_stream(const std::vector<std::int64_t>& t, const std::vector<std::int64_t>& records,
                                      const std::string& sequence, const std::string& stream, double gap_factor,
                                      std::vector<QaFinding>& qa) {
  const std::vector<std::size_t> kept = check_order(t, records, sequence, stream, qa);
  if (kept.size() < 3) return kept;
  std::vector<std::int64_t> steps;
  for (std::size_t k = 1; k < kept.size(); ++k) steps.push_back(t[kept[k]] - t[kept[k - 1]]);
  std::vector<std::int64_t> sorted = steps;
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2), sorted.end());
  const double median = static_cast<double>(sorted[sorted.size() / 2]);
  for (std::size_t k = 0; k < steps.size(); ++k) {
    if (static_cast<double>(steps[k]) > gap_factor * median) {
      qa.push_back({sequence, "gap", records[kept[k + 1]],
                    stream + ": " + text::format_double(static_cast<double>(steps[k]) * 1e-9) + " s before record " +
                        std::to_string(records[kept[k + 1]]) + " (median " + text::format_double(median * 1e-9) +
                        " s)"});
    }
  }
  return kept;
}

ConvertSummary convert(std::vector<SourceSequence> seqs, const std::string& source_kind, const fs::path& out,
                       const ConvertOptions& opts, const std::string& provenance_in) {
  const auto t_start = std::chrono::steady_clock::now();
  detail::validate_inputs(seqs, opts);
  json provenance = json::parse(provenance_in);
  const std::string recipe = detail::recipe_of(provenance, seqs, source_kind);
  provenance["recipe"] = recipe;

  ConvertSummary summary;
  const GeoPoint origin = detail::choose_origin(seqs, opts.origin);
  const LocalFrame frame(opts.frame, origin);
  detail::Frames frames = detail::interpolate_frames(seqs, frame, opts, summary.qa);
  detail::check_strict(opts, summary.qa);

  detail::OutputStage output(out, recipe, opts.overwrite);
  const auto luts = detail::prepare_decoding(seqs, opts.images == "copy");
  const detail::ImageResults images = detail::store_images(frames.pending, seqs, luts, output, opts, source_kind);
  summary.images_reused = images.reused;
  summary.images_written = images.written;
  detail::report_unreadable(frames.pending, seqs, images, summary.qa);
  for (std::size_t si = 0; si < seqs.size(); ++si)
    if (seqs[si].camera)
      frames.sequences[si].info.camera = detail::stored_camera(*seqs[si].camera, seqs[si].decode, opts);
  detail::check_image_sizes(frames.pending, seqs, images, opts, summary.qa);
  detail::check_strict(opts, summary.qa);

  detail::place_frames(frames, images.failed, seqs, opts);
  for (const Sequence& s : frames.sequences) summary.frames += s.info.frames;
  output.commit(detail::make_manifest(source_kind, opts, origin, frames.sequences, summary.qa, provenance.dump()),
                frames.sequences);
  summary.sequences = static_cast<std::int64_t>(frames.sequences.size());
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  return summary;
}

}  // namespace dgkit::convert
