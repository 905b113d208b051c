#include "source_command.hpp"

#include <iostream>
#include <type_traits>

#include "dgkit/core/error.hpp"
#include "dgkit/core/progress.hpp"
#include "dgkit/core/text.hpp"

namespace dgkit::tools::dgconvert {

namespace {
// --frame of a source without the devkit's projection: kFrameKindNames' "enu" only.
constexpr auto kEnuOnly = make_enum_table<FrameKind>({{FrameKind::kEnuWgs84, "enu"}});
}  // namespace

void add_pipeline_options(CLI::App* cmd, PipelineArgs& a, bool kitti_mercator, bool images_may_be_dir) {
  if (kitti_mercator)
    add_enum(cmd, "--frame", a.conv.frame, kFrameKindNames,
             "local frame: enu (WGS84 ellipsoid, tangent plane) or kitti-mercator (devkit)");
  else
    add_enum(cmd, "--frame", a.conv.frame, kEnuOnly, "local frame: enu (WGS84 ellipsoid, tangent plane)");
  name_flag("frame", "--frame");
  cmd->add_option("--origin", a.origin, "frame origin LAT,LON,ALT (default: see the source's page)");
  name_flag("origin", "--origin");
  if (images_may_be_dir)
    cmd->add_option("--images", a.conv.images,
                    "copy (decode, resize into images/) or reference; or, for a recorder file, "
                    "the folder of its frame-numbered images (same as --image-dir)")
        ->capture_default_str();
  else
    cmd->add_option("--images", a.conv.images, "copy (decode, resize into images/) or reference")
        ->check(CLI::IsMember({"copy", "reference"}))
        ->capture_default_str();
  name_flag("images", "--images");
  cmd->add_option("--width", a.conv.width, "stored image width (px)")->capture_default_str();
  name_flag("width", "--width");
  cmd->add_option("--height", a.conv.height, "stored image height (px)")->capture_default_str();
  name_flag("height", "--height");
  cmd->add_flag("--strict", a.conv.strict, "QA findings are errors (exit 1)");
  name_flag("strict", "--strict");
  cmd->add_option("--gap-factor", a.conv.gap_factor, "a time step over this times the median is a gap")
      ->capture_default_str();
  name_flag("gap_factor", "--gap-factor");
  cmd->add_option("--pose-tolerance", a.conv.pose_tolerance_s,
                  "extrapolate poses at most this far past their range (s)")
      ->capture_default_str();
  name_flag("pose_tolerance_s", "--pose-tolerance");
  cmd->add_option("--max-pose-gap", a.conv.max_pose_gap_s, "never interpolate across a longer pose gap (s)")
      ->capture_default_str();
  name_flag("max_pose_gap_s", "--max-pose-gap");
  cmd->add_option("--threads", a.conv.threads, "worker threads (0: all cores)")->capture_default_str();
  name_flag("threads", "--threads");
  cmd->add_flag("--overwrite", a.conv.overwrite, "replace an existing dataset made with other inputs or options");
  name_flag("overwrite", "--overwrite");
  cmd->add_flag("--json", a.json, "print the summary as JSON");
  cmd->add_flag("--no-progress", a.no_progress, "no progress bar even on a terminal");
}

void add_env_option(CLI::App* cmd, std::vector<std::string>& env, const std::string& help) {
  cmd->add_option("--env", env, help);
  name_flag("env", "--env");
}

convert::ConvertOptions resolve_pipeline_options(const PipelineArgs& a) {
  convert::ConvertOptions conv = a.conv;
  if (!a.origin.empty()) conv.origin = parse_lat_lon_flag("--origin", a.origin, LatLonAlt::kRequired);
  conv.progress = !a.no_progress && Progress::stderr_is_terminal();
  throw_if_invalid(conv.check());
  return conv;
}

nlohmann::json pipeline_options_json(const PipelineArgs& a) {
  nlohmann::json j = nlohmann::json::object();
  a.conv.output_fields([&](const char* key, const auto& value) {
    using T = std::decay_t<decltype(value)>;
    if constexpr (std::is_same_v<T, FrameKind>)
      j[key] = std::string(kFrameKindNames.name(value));
    else if constexpr (std::is_same_v<T, std::optional<GeoPoint>>)
      j[key] = a.origin;  // as given: the recipes of existing outputs hold the text
    else
      j[key] = value;
  });
  return j;
}

EnvLabels parse_env_labels(const std::vector<std::string>& env, std::string default_label) {
  EnvLabels labels{std::move(default_label), {}};
  for (const auto& e : env) {
    const auto eq = e.find('=');
    const std::string label = eq == std::string::npos ? e : e.substr(eq + 1);
    if (!text::is_safe_name(label)) throw OptionError("env", "'" + label + "'", "not a valid label ([A-Za-z0-9_.+-])");
    if (eq == std::string::npos)
      labels.all = label;
    else
      labels.by_name[e.substr(0, eq)] = label;
  }
  return labels;
}

std::vector<convert::SourceSequence> read_inputs(
    const std::vector<std::string>& inputs, EnvLabels labels, const std::string& noun,
    const std::function<convert::SourceSequence(const std::string& input, const std::string& env)>& read) {
  std::vector<convert::SourceSequence> seqs;
  for (const auto& input : inputs) {
    convert::SourceSequence s = read(input, labels.all);
    if (const auto it = labels.by_name.find(s.name); it != labels.by_name.end()) {
      s.env = it->second;
      labels.by_name.erase(it);
    }
    seqs.push_back(std::move(s));
  }
  if (!labels.by_name.empty())
    throw UsageError("--env: no " + noun + " named '" + labels.by_name.begin()->first + "' among the inputs");
  return seqs;
}

void convert_and_report(std::vector<convert::SourceSequence> seqs, const std::string& kind, const std::string& output,
                        const PipelineArgs& a, nlohmann::json options) {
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
    std::cout << nlohmann::json{{"output", output},
                                {"sequences", summary.sequences},
                                {"frames", summary.frames},
                                {"images_written", summary.images_written},
                                {"images_reused", summary.images_reused},
                                {"seconds", summary.seconds},
                                {"qa", q}}
                     .dump(2)
              << "\n";
  } else {
    std::cout << "converted " << summary.sequences << " sequence(s), " << summary.frames << " frames ("
              << summary.images_written << " images written, " << summary.images_reused << " reused) -> " << output
              << "\n"
              << "QA findings: " << qa.size() << "\n";
  }
}

}  // namespace dgkit::tools::dgconvert
