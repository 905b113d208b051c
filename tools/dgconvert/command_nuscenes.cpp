// dgconvert nuscenes DATAROOT --version V [--scene NAME...] -o OUT
#include <memory>

#include "commands.hpp"
#include "dgkit/convert/nuscenes.hpp"
#include "dgkit/core/error.hpp"
#include "source_command.hpp"

namespace dgkit::tools::dgconvert {

namespace {

struct NuScenesArgs {
  std::string dataroot;
  std::string output;
  std::vector<std::string> env;  // LABEL for all, or SCENE=LABEL
  convert::NuScenesOptions ns;   // the reader's flags bind here
  PipelineArgs pipe;
};

void run(NuScenesArgs a) {
  throw_if_invalid(a.ns.check());
  EnvLabels env = parse_env_labels(a.env, "");  // default: each scene's log.location
  (void)resolve_pipeline_options(a.pipe);
  a.ns.env = env.all;
  auto seqs = convert::NuScenesReader(a.ns).read_scenes(a.dataroot);
  for (auto& s : seqs)
    if (const auto it = env.by_name.find(s.name); it != env.by_name.end()) {
      s.env = it->second;
      env.by_name.erase(it);
    }
  if (!env.by_name.empty())
    throw UsageError("--env: no scene named '" + env.by_name.begin()->first + "' among the scenes read");
  nlohmann::json options{{"version", a.ns.version},
                         {"scenes", a.ns.scenes},
                         {"locations", a.ns.locations},
                         {"channel", a.ns.channel},
                         {"key_frames_only", a.ns.key_frames_only},
                         {"env", a.env},
                         {"max_pose_time_offset_s", a.ns.max_pose_time_offset_s}};
  convert_and_report(std::move(seqs), "nuscenes", a.output, a.pipe, std::move(options));
}

}  // namespace

void add_nuscenes(CLI::App& app) {
  const auto info = convert::NuScenesReader({}).info();
  auto a = std::make_shared<NuScenesArgs>();
  CLI::App* cmd =
      app.add_subcommand(std::string(info.name), std::string(info.description) + " (" + std::string(info.doc) + ")");
  cmd->add_option("dataroot", a->dataroot, "nuScenes DATAROOT (holding VERSION/*.json, samples/, sweeps/)")->required();
  cmd->add_option("-o,--output", a->output, "output dataset folder")->required();
  add_field(cmd, "--version", a->ns.version, "version", "the tables' folder under DATAROOT")->capture_default_str();
  add_field(cmd, "--scene", a->ns.scenes, "scenes", "scene name to convert (repeatable; default: every scene)");
  add_field(cmd, "--location", a->ns.locations, "locations",
            "only the scenes of this log location (repeatable), e.g. boston-seaport, singapore-onenorth");
  add_field(cmd, "--channel", a->ns.channel, "channel", "camera channel (sensor.channel)")->capture_default_str();
  cmd->add_flag("--key-frames", a->ns.key_frames_only, "only the 2 Hz key frames (default: key frames and sweeps)");
  name_flag("key_frames_only", "--key-frames");
  add_field(cmd, "--max-pose-time-offset", a->ns.max_pose_time_offset_s, "max_pose_time_offset_s",
            "an ego pose further than this from its image's time (s) is a QA finding")
      ->capture_default_str();
  add_env_option(cmd, a->env,
                 "environment label: LABEL for all scenes, or SCENE=LABEL (repeatable); default: the log's location");
  add_pipeline_options(cmd, a->pipe);
  cmd->callback([a] { run(*a); });
}

}  // namespace dgkit::tools::dgconvert
