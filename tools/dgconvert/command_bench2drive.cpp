// dgconvert bench2drive CLIP... -o OUT
#include <memory>

#include "commands.hpp"
#include "dgkit/convert/bench2drive.hpp"
#include "dgkit/convert/carla.hpp"
#include "dgkit/core/error.hpp"
#include "source_command.hpp"

namespace dgkit::tools::dgconvert {

namespace {

struct Bench2DriveArgs {
  std::vector<std::string> clips;
  std::string output;
  std::vector<std::string> env;  // LABEL for all, or CLIP=LABEL
  std::string xodr_dir, georef;
  convert::Bench2DriveOptions b2d;  // the reader's flags bind here
  PipelineArgs pipe;
};

void run(Bench2DriveArgs a) {
  convert::Bench2DriveOptions& bo = a.b2d;
  if (!a.xodr_dir.empty() && !a.georef.empty()) throw UsageError("--xodr-dir and --georef: give one of them");
  if (!a.xodr_dir.empty() && !std::filesystem::is_directory(a.xodr_dir))
    throw UsageError("--xodr-dir " + a.xodr_dir + ": not a folder");
  bo.xodr_dir = a.xodr_dir;
  if (!a.georef.empty()) bo.georef = parse_lat_lon_flag("--georef", a.georef);
  throw_if_invalid(bo.check());
  EnvLabels env = parse_env_labels(a.env, "");  // default: the clip name's weather, town or scenario
  (void)resolve_pipeline_options(a.pipe);
  auto seqs = read_inputs(a.clips, std::move(env), "clip", [&](const std::string& clip, const std::string& label) {
    bo.env = label;
    return convert::Bench2DriveReader(bo).read(clip);
  });
  nlohmann::json options{{"env", a.env},
                         {"env_by", std::string(convert::kB2dEnvByNames.name(bo.env_by))},
                         {"pose", std::string(convert::kB2dPoseNames.name(bo.pose))},
                         {"fps", bo.fps},
                         {"xodr_dir", a.xodr_dir},
                         {"georef", a.georef},
                         {"heading_tolerance_deg", bo.heading_tolerance_deg},
                         {"position_tolerance_m", bo.position_tolerance_m}};
  convert_and_report(std::move(seqs), "bench2drive", a.output, a.pipe, std::move(options));
}

}  // namespace

void add_bench2drive(CLI::App& app) {
  const auto info = convert::Bench2DriveReader({}).info();
  auto a = std::make_shared<Bench2DriveArgs>();
  CLI::App* cmd =
      app.add_subcommand(std::string(info.name), std::string(info.description) + " (" + std::string(info.doc) + ")");
  cmd->add_option("clips", a->clips, "clip folders (holding anno/ and camera/rgb_front/)")->required();
  cmd->add_option("-o,--output", a->output, "output dataset folder")->required();
  add_enum(cmd, "--env-by", a->b2d.env_by, convert::kB2dEnvByNames,
           "environment of each clip when --env does not name one: the clip name's WeatherN, TownNN or scenario");
  name_flag("env_by", "--env-by");
  add_enum(cmd, "--pose", a->b2d.pose, convert::kB2dPoseNames,
           "ego pose: anno (x, y, compass theta) or box (the ego box's world2ego, full attitude)");
  name_flag("pose", "--pose");
  add_field(cmd, "--fps", a->b2d.fps, "fps", "frame rate of the NNNNN numbering (Hz)")->capture_default_str();
  cmd->add_option("--xodr-dir", a->xodr_dir,
                  "folder of the towns' OpenDRIVE maps (TownNN.xodr): each clip placed at its town's <geoReference>");
  name_flag("xodr_dir", "--xodr-dir");
  cmd->add_option("--georef", a->georef, "map georeference LAT,LON[,ALT] (default 0,0,0 as CARLA)");
  name_flag("georef", "--georef");
  add_field(cmd, "--heading-tolerance", a->b2d.heading_tolerance_deg, "heading_tolerance_deg",
            "theta and world2ego's yaw may differ by this much (deg) before a QA finding")
      ->capture_default_str();
  add_field(cmd, "--position-tolerance", a->b2d.position_tolerance_m, "position_tolerance_m",
            "x, y and world2ego's translation may differ by this much (m) before a QA finding")
      ->capture_default_str();
  add_env_option(cmd, a->env,
                 "environment label: LABEL for all clips, or CLIP=LABEL (repeatable); default: see --env-by");
  add_pipeline_options(cmd, a->pipe);
  cmd->callback([a] { run(*a); });
}

}  // namespace dgkit::tools::dgconvert
