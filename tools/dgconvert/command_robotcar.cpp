// dgconvert robotcar RUN... -o OUT
#include <memory>

#include "commands.hpp"
#include "dgkit/convert/robotcar.hpp"
#include "dgkit/core/error.hpp"
#include "dgkit/core/text.hpp"
#include "source_command.hpp"

namespace dgkit::tools::dgconvert {

namespace {

struct RobotCarArgs {
  std::vector<std::string> runs;
  std::string output;
  convert::RobotCarPoses poses = convert::RobotCarPoses::kVoIns;
  std::string camera = "stereo/centre";
  std::vector<std::string> env;  // LABEL for all, or RUN=LABEL
  std::string models, extrinsics, crop, lut;
  PipelineArgs pipe;
};

std::array<int, 4> parse_crop(const std::string& s) {
  const auto parts = text::split(s, ',');
  std::array<int, 4> c{};
  bool ok = parts.size() == 4;
  for (std::size_t i = 0; ok && i < 4; ++i) {
    std::int64_t v;
    ok = text::parse_int64(text::trim(parts[i]), v) && v >= 0 && v <= 1 << 16;
    c[i] = static_cast<int>(v);
  }
  if (!ok || c[2] == 0 || c[3] == 0) throw UsageError("--crop: expected X,Y,W,H in pixels (W, H > 0), got '" + s + "'");
  return c;
}

void run(const RobotCarArgs& a) {
  convert::RobotCarOptions ro;
  ro.poses = a.poses;
  ro.camera = a.camera;
  ro.models = a.models;
  ro.extrinsics = a.extrinsics;
  ro.lut = a.lut;
  if (!a.crop.empty()) ro.crop = parse_crop(a.crop);
  if (!a.lut.empty() && a.pipe.conv.images != "copy")
    throw UsageError("--lut: only with --images copy (referenced images are left as recorded)");
  EnvLabels env = parse_env_labels(a.env, "");  // default: each run's date-time
  // Validate everything before the (slow) reading.
  (void)resolve_pipeline_options(a.pipe);
  auto seqs = read_inputs(a.runs, std::move(env), "run", [&](const std::string& run, const std::string& label) {
    ro.env = label;
    return convert::RobotCarReader(ro).read(run);
  });
  nlohmann::json options{
      {"poses", std::string(convert::kRobotCarPosesNames.name(a.poses))},
      {"camera", a.camera},
      {"env", a.env},
      {"models", ro.models.empty() ? convert::robotcar_default_models().string() : a.models},
      {"extrinsics", ro.extrinsics.empty() ? convert::robotcar_default_extrinsics().string() : a.extrinsics},
      {"crop", a.crop},
      {"lut", a.lut}};
  convert_and_report(std::move(seqs), "robotcar", a.output, a.pipe, std::move(options));
}

}  // namespace

void add_robotcar(CLI::App& app) {
  const auto info = convert::RobotCarReader({}).info();
  auto a = std::make_shared<RobotCarArgs>();
  CLI::App* cmd =
      app.add_subcommand(std::string(info.name), std::string(info.description) + " (" + std::string(info.doc) + ")");
  cmd->add_option("runs", a->runs, "RobotCar run folders (YYYY-MM-DD-HH-MM-SS)")->required();
  cmd->add_option("-o,--output", a->output, "output dataset folder")->required();
  add_enum(cmd, "--poses", a->poses, convert::kRobotCarPosesNames,
           "pose source: ins, vo, or vo+ins (VO shape fitted to the INS, INS velocity)");
  name_flag("poses", "--poses");
  cmd->add_option("--camera", a->camera, "camera: stereo/centre|left|right, mono_left|right|rear")
      ->check(CLI::IsMember({"stereo/centre", "stereo/left", "stereo/right", "mono_left", "mono_right", "mono_rear"}))
      ->capture_default_str();
  name_flag("camera", "--camera");
  add_env_option(cmd, a->env,
                 "environment label: LABEL for all runs, or RUN=LABEL (repeatable); default: the run's date-time");
  cmd->add_option("--models", a->models, "RobotCar SDK models folder (default: bundled copy)");
  name_flag("models", "--models");
  cmd->add_option("--extrinsics", a->extrinsics, "RobotCar SDK extrinsics folder (default: bundled copy)");
  name_flag("extrinsics", "--extrinsics");
  cmd->add_option("--crop", a->crop,
                  "crop X,Y,W,H of the native image before resizing "
                  "(the paper: 0,200,1280,760)");
  name_flag("crop", "--crop");
  cmd->add_option("--lut", a->lut, "undistortion LUT (float64 u plane then v plane, SDK layout)");
  name_flag("lut", "--lut");
  add_pipeline_options(cmd, a->pipe);
  cmd->callback([a] { run(*a); });
}

}  // namespace dgkit::tools::dgconvert
