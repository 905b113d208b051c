// dgconvert kitti DRIVE... -o OUT
#include <iostream>
#include <map>
#include <memory>

#include "../common/cli.hpp"
#include "commands.hpp"
#include "dgkit/convert/kitti.hpp"
#include "dgkit/convert/pipeline.hpp"
#include "dgkit/core/error.hpp"
#include "dgkit/core/progress.hpp"
#include "dgkit/core/text.hpp"

namespace dgkit::tools::dgconvert {

namespace {

struct KittiArgs {
  std::vector<std::string> drives;
  std::string output;
  std::string camera = "image_02";
  std::vector<std::string> env;  // LABEL for all, or DRIVE=LABEL
  std::string frame = "enu";
  std::string origin;  // lat,lon,alt
  bool json = false;
  bool no_progress = false;
  convert::ConvertOptions conv;
};

GeoPoint parse_origin(const std::string& s) {
  const auto parts = text::split(s, ',');
  GeoPoint g;
  if (parts.size() != 3 || !text::parse_double(text::trim(parts[0]), g.lat) ||
      !text::parse_double(text::trim(parts[1]), g.lon) ||
      !text::parse_double(text::trim(parts[2]), g.alt))
    throw UsageError("--origin: expected LAT,LON,ALT in degrees and metres, got '" + s + "'");
  return g;
}

void print_findings(const std::vector<QaFinding>& qa) {
  const std::size_t shown = std::min<std::size_t>(qa.size(), 20);
  for (std::size_t i = 0; i < shown; ++i)
    std::cerr << "dgconvert: warning: " << qa[i].sequence << ": " << qa[i].kind << ": "
              << qa[i].detail << "\n";
  if (qa.size() > shown)
    std::cerr << "dgconvert: warning: ... and " << qa.size() - shown
              << " more QA findings (see dataset.json)\n";
}

void run(const KittiArgs& a) {
  convert::ConvertOptions conv = a.conv;
  if (!parse_frame_kind(a.frame, conv.frame))
    throw UsageError("--frame: expected 'enu' or 'kitti-mercator', got '" + a.frame + "'");
  if (!a.origin.empty()) conv.origin = parse_origin(a.origin);
  conv.progress = !a.no_progress && Progress::stderr_is_terminal();

  std::string default_env = "kitti";
  std::map<std::string, std::string> env_of;
  for (const auto& e : a.env) {
    const auto eq = e.find('=');
    const std::string label = eq == std::string::npos ? e : e.substr(eq + 1);
    if (!text::is_safe_name(label))
      throw UsageError("--env: '" + label + "' is not a valid label ([A-Za-z0-9_.+-])");
    if (eq == std::string::npos) default_env = label;
    else env_of[e.substr(0, eq)] = label;
  }

  std::vector<convert::SourceSequence> seqs;
  for (const auto& d : a.drives) {
    convert::KittiOptions ko;
    ko.camera = a.camera;
    ko.env = default_env;
    convert::SourceSequence s = convert::KittiReader(ko).read(d);
    if (const auto it = env_of.find(s.name); it != env_of.end()) {
      s.env = it->second;
      env_of.erase(it);
    }
    seqs.push_back(std::move(s));
  }
  if (!env_of.empty())
    throw UsageError("--env: no drive named '" + env_of.begin()->first + "' among the inputs");

  nlohmann::json options{
      {"camera", a.camera}, {"env", a.env}, {"frame", a.frame},
      {"origin", a.origin}, {"images", conv.images}, {"width", conv.width},
      {"height", conv.height}, {"strict", conv.strict}, {"gap_factor", conv.gap_factor},
      {"pose_tolerance_s", conv.pose_tolerance_s}, {"max_pose_gap_s", conv.max_pose_gap_s}};
  const auto summary =
      convert::convert(std::move(seqs), "kitti", a.output, conv, provenance(options).dump());
  print_findings(summary.qa);
  if (a.json) {
    nlohmann::json qa = nlohmann::json::array();
    for (const auto& q : summary.qa)
      qa.push_back({{"sequence", q.sequence}, {"kind", q.kind}, {"index", q.index}, {"detail", q.detail}});
    std::cout << nlohmann::json{{"output", a.output}, {"sequences", summary.sequences},
                                {"frames", summary.frames},
                                {"images_written", summary.images_written},
                                {"images_reused", summary.images_reused},
                                {"seconds", summary.seconds}, {"qa", qa}}
                     .dump(2)
              << "\n";
  } else {
    std::cout << "converted " << summary.sequences << " sequence(s), " << summary.frames
              << " frames (" << summary.images_written << " images written, "
              << summary.images_reused << " reused) -> " << a.output << "\n"
              << "QA findings: " << summary.qa.size() << "\n";
  }
}

}  // namespace

void add_kitti(CLI::App& app) {
  const convert::KittiReader probe({});
  const auto info = probe.info();
  auto a = std::make_shared<KittiArgs>();
  CLI::App* cmd = app.add_subcommand(std::string(info.name),
                                     std::string(info.description) + " (" + std::string(info.doc) + ")");
  cmd->add_option("drives", a->drives, "KITTI raw drive folders (<date>_drive_NNNN_sync)")
      ->required();
  cmd->add_option("-o,--output", a->output, "output dataset folder")->required();
  cmd->add_option("--camera", a->camera, "camera folder")
      ->check(CLI::IsMember({"image_00", "image_01", "image_02", "image_03"}))
      ->capture_default_str();
  cmd->add_option("--env", a->env,
                  "environment label: LABEL for all drives, or DRIVE=LABEL (repeatable); "
                  "default 'kitti'");
  cmd->add_option("--frame", a->frame,
                  "local frame: enu (WGS84 ellipsoid, tangent plane) or kitti-mercator (devkit)")
      ->capture_default_str();
  cmd->add_option("--origin", a->origin, "frame origin LAT,LON,ALT (default: first pose)");
  cmd->add_option("--images", a->conv.images, "copy (resize into images/) or reference")
      ->check(CLI::IsMember({"copy", "reference"}))
      ->capture_default_str();
  cmd->add_option("--width", a->conv.width, "stored image width (px)")->capture_default_str();
  cmd->add_option("--height", a->conv.height, "stored image height (px)")->capture_default_str();
  cmd->add_flag("--strict", a->conv.strict, "QA findings are errors (exit 1)");
  cmd->add_option("--gap-factor", a->conv.gap_factor,
                  "a time step over this times the median is a gap")
      ->capture_default_str();
  cmd->add_option("--pose-tolerance", a->conv.pose_tolerance_s,
                  "extrapolate poses at most this far past their range (s)")
      ->capture_default_str();
  cmd->add_option("--max-pose-gap", a->conv.max_pose_gap_s,
                  "never interpolate across a longer pose gap (s)")
      ->capture_default_str();
  cmd->add_option("--threads", a->conv.threads, "worker threads (0: all cores)")
      ->capture_default_str();
  cmd->add_flag("--overwrite", a->conv.overwrite,
                "replace an existing dataset made with other inputs or options");
  cmd->add_flag("--json", a->json, "print the summary as JSON");
  cmd->add_flag("--no-progress", a->no_progress, "no progress bar even on a terminal");
  cmd->callback([a] { run(*a); });
}

}  // namespace dgkit::tools::dgconvert
