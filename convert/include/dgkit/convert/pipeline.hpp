#pragma once
// The shared half of every conversion: QA of the time streams, projection into the dataset
// frame, interpolation of poses to image times, parallel image processing, atomic writing
// and resumption.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "dgkit/convert/source.hpp"
#include "dgkit/core/dataset.hpp"

namespace dgkit::convert {

struct ConvertOptions {
  FrameKind frame = FrameKind::kEnuWgs84;  // kFrameKindNames: enu | kitti-mercator
  std::optional<GeoPoint> origin;          // default: first pose of the first sequence
  std::string images = "copy";             // copy (resized into images/) | reference
  int width = 400;                         // stored image size (copy mode)
  int height = 200;
  bool strict = false;             // QA findings become errors
  double gap_factor = 1.5;         // a step over gap_factor x median is a gap
  double pose_tolerance_s = 0.02;  // extrapolate poses at most this far
  double max_pose_gap_s = 0.5;     // never interpolate across a longer pose gap
  int threads = 0;                 // 0: all cores
  bool overwrite = false;          // replace a different existing dataset
  bool progress = false;           // progress bar on stderr

  // Empty when valid, else "field = value: rule" (OptionError's form; e.g. "width = 4: expected
  // 8..8192 pixels").
  std::string check() const;

  // Calls f(name, member) for each field that decides the output, each once, in this order: the
  // recipe that a re-run must match to resume (the provenance's "options", tools/dgconvert) is
  // written from this list, so a field added here can never be missing from it. The names are
  // the recipe's JSON keys. threads, overwrite and progress change how, not what, and are not
  // listed.
  template <class F>
  void output_fields(F&& f) const {
    f("frame", frame);
    f("origin", origin);
    f("images", images);
    f("width", width);
    f("height", height);
    f("strict", strict);
    f("gap_factor", gap_factor);
    f("pose_tolerance_s", pose_tolerance_s);
    f("max_pose_gap_s", max_pose_gap_s);
  }
};

struct ConvertSummary {
  std::int64_t sequences = 0;
  std::int64_t frames = 0;
  std::int64_t images_written = 0;
  std::int64_t images_reused = 0;  // adopted from an interrupted earlier run
  std::vector<QaFinding> qa;
  double seconds = 0.0;
};

// Positions of the longest strictly increasing subsequence of t (the fewest records dropped
// to make the stream increasing); among equally long ones, the earliest records.
std::vector<std::size_t> increasing_subset(const std::vector<std::int64_t>& t);

// The ordering half of check_stream: increasing_subset, each dropped record a finding
// ("duplicate_time" or "non_monotonic_time") naming its kept neighbours. Returns the kept
// positions.
std::vector<std::size_t> check_order(const std::vector<std::int64_t>& t_ns, const std::vector<std::int64_t>& records,
                                     const std::string& sequence, const std::string& stream,
                                     std::vector<QaFinding>& qa);

// QA of one time stream: drops the fewest records that make the stamps strictly increasing
// (increasing_subset; each dropped record is a finding) and records gaps.
// records[i] is the source record number of t_ns[i] (used in findings). Returns the kept
// positions.
std::vector<std::size_t> check_stream(const std::vector<std::int64_t>& t_ns, const std::vector<std::int64_t>& records,
                                      const std::string& sequence, const std::string& stream, double gap_factor,
                                      std::vector<QaFinding>& qa);

// Converts the sequences into a dataset at out. provenance_json is stored in the manifest
// (the tool's command line and effective options); its "options" and the inputs define the
// recipe that a re-run must match to resume.
ConvertSummary convert(std::vector<SourceSequence> sequences, const std::string& source_kind,
                       const std::filesystem::path& out, const ConvertOptions& opts,
                       const std::string& provenance_json);

}  // namespace dgkit::convert
