#include "source_command.hpp"

#include <iostream>

#include "dgkit/core/error.hpp"
#include "dgkit/core/progress.hpp"
#include "dgkit/core/text.hpp"

namespace dgkit::tools::dgconvert {

void add_pipeline_options(CLI::App* cmd, PipelineArgs& a, bool kitti_mercator, bool images_may_be_dir) {
  if (kitti_mercator)
    cmd->add_option("--frame", a.frame,
                    "local frame: enu (WGS84 ellipsoid, tangent plane) or kitti-mercator (devkit)")
        ->check(CLI::IsMember({"enu", "kitti-mercator"}))
        ->capture_default_str();
  else
    cmd->add_option("--frame", a.frame, "local frame: enu (WGS84 ellipsoid, tangent plane)")
        ->check(CLI::IsMember({"enu"}))
        ->capture_default_str();
  cmd->add_option("--origin", a.origin, "frame origin LAT,LON,ALT (default: see the source's page)");
  if (images_may_be_dir)
    cmd->add_option("--images", a.conv.images,
                    "copy (decode, resize into images/) or reference; or, for a recorder file, "
                    "the folder of its frame-numbered images (same as --image-dir)")
        ->capture_default_str();
  else
    cmd->add_option("--images", a.conv.images, "copy (decode, resize into images/) or reference")
        ->check(CLI::IsMember({"copy", "reference"}))
        ->capture_default_str();
  cmd->add_option("--width", a.conv.width, "stored image width (px)")->capture_default_str();
  cmd->add_option("--height", a.conv.height, "stored image height (px)")->capture_default_str();
  cmd->add_flag("--strict", a.conv.strict, "QA findings are errors (exit 1)");
  cmd->add_option("--gap-factor", a.conv.gap_factor, "a time step over this times the median is a gap")
      ->capture_default_str();
  cmd->add_option("--pose-tolerance", a.conv.pose_tolerance_s,
                  "extrapolate poses at most this far past their range (s)")
      ->capture_default_str();
  cmd->add_option("--max-pose-gap", a.conv.max_pose_gap_s, "never interpolate across a longer pose gap (s)")
      ->capture_default_str();
  cmd->add_option("--threads", a.conv.threads, "worker threads (0: all cores)")->capture_default_str();
  cmd->add_flag("--overwrite", a.conv.overwrite, "replace an existing dataset made with other inputs or options");
  cmd->add_flag("--json", a.json, "print the summary as JSON");
  cmd->add_flag("--no-progress", a.no_progress, "no progress bar even on a terminal");
}

convert::ConvertOptions resolve_pipeline_options(const PipelineArgs& a) {
  convert::ConvertOptions conv = a.conv;
  if (!parse_frame_kind(a.frame, conv.frame))
    throw UsageError("--frame: expected 'enu' or 'kitti-mercator', got '" + a.frame + "'");
  if (!a.origin.empty()) {
    const auto parts = text::split(a.origin, ',');
    GeoPoint g;
    if (parts.size() != 3 || !text::parse_double(text::trim(parts[0]), g.lat) ||
        !text::parse_double(text::trim(parts[1]), g.lon) ||
        !text::parse_double(text::trim(parts[2]), g.alt))
      throw UsageError("--origin: expected LAT,LON,ALT in degrees and metres, got '" + a.origin + "'");
    conv.origin = g;
  }
  conv.progress = !a.no_progress && Progress::stderr_is_terminal();
  if (const std::string err = conv.check(); !err.empty()) throw UsageError(err);
  return conv;
}

nlohmann::json pipeline_options_json(const PipelineArgs& a) {
  return {{"frame", a.frame}, {"origin", a.origin}, {"images", a.conv.images},
          {"width", a.conv.width}, {"height", a.conv.height}, {"strict", a.conv.strict},
          {"gap_factor", a.conv.gap_factor}, {"pose_tolerance_s", a.conv.pose_tolerance_s},
          {"max_pose_gap_s", a.conv.max_pose_gap_s}};
}

std::map<std::string, std::string> parse_env_labels(const std::vector<std::string>& env,
                                                    std::string& default_label) {
  std::map<std::string, std::string> env_of;
  for (const auto& e : env) {
    const auto eq = e.find('=');
    const std::string label = eq == std::string::npos ? e : e.substr(eq + 1);
    if (!text::is_safe_name(label))
      throw UsageError("--env: '" + label + "' is not a valid label ([A-Za-z0-9_.+-])");
    if (eq == std::string::npos) default_label = label;
    else env_of[e.substr(0, eq)] = label;
  }
  return env_of;
}

void convert_and_report(std::vector<convert::SourceSequence> seqs, const std::string& kind,
                        const std::string& output, const PipelineArgs& a, nlohmann::json options) {
  const convert::ConvertOptions conv = resolve_pipeline_options(a);
  options.update(pipeline_options_json(a));
  const auto summary = convert::convert(std::move(seqs), kind, output, conv, provenance(options).dump());
  const auto& qa = summary.qa;
  const std::size_t shown = std::min<std::size_t>(qa.size(), 20);
  for (std::size_t i = 0; i < shown; ++i)
    std::cerr << "dgconvert: warning: " << qa[i].sequence << ": " << qa[i].kind << ": " << qa[i].detail << "\n";
  if (qa.size() > shown)
    std::cerr << "dgconvert: warning: ... and " << qa.size() - shown << " more QA findings (see dataset.json)\n";
  if (a.json) {
    nlohmann::json q = nlohmann::json::array();
    for (const auto& f : qa)
      q.push_back({{"sequence", f.sequence}, {"kind", f.kind}, {"index", f.index}, {"detail", f.detail}});
    std::cout << nlohmann::json{{"output", output}, {"sequences", summary.sequences},
                                {"frames", summary.frames}, {"images_written", summary.images_written},
                                {"images_reused", summary.images_reused}, {"seconds", summary.seconds},
                                {"qa", q}}
                     .dump(2)
              << "\n";
  } else {
    std::cout << "converted " << summary.sequences << " sequence(s), " << summary.frames << " frames ("
              << summary.images_written << " images written, " << summary.images_reused
              << " reused) -> " << output << "\n"
              << "QA findings: " << qa.size() << "\n";
  }
}

}  // namespace dgkit::tools::dgconvert
