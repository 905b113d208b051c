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
  std::string poses = "vo+ins";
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
  if (!ok || c[2] == 0 || c[3] == 0)
    throw UsageError("--crop: expected X,Y,W,H in pixels (W, H > 0), got '" + s + "'");
  return c;
}

void run(const RobotCarArgs& a) {
  convert::RobotCarOptions ro;
  if (!convert::parse_robotcar_poses(a.poses, ro.poses))
    throw UsageError("--poses: expected 'ins', 'vo' or 'vo+ins', got '" + a.poses + "'");
  ro.camera = a.camera;
  ro.models = a.models;
  ro.extrinsics = a.extrinsics;
  ro.lut = a.lut;
  if (!a.crop.empty()) ro.crop = parse_crop(a.crop);
  if (!a.lut.empty() && a.pipe.conv.images != "copy")
    throw UsageError("--lut: only with --images copy (referenced images are left as recorded)");
  std::string default_env;  // empty: each run's date-time
  auto env_of = parse_env_labels(a.env, default_env);
  // Validate everything before the (slow) reading.
  (void)resolve_pipeline_options(a.pipe);

  std::vector<convert::SourceSequence> seqs;
  for (const auto& r : a.runs) {
    ro.env = default_env;
    convert::SourceSequence s = convert::RobotCarReader(ro).read(r);
    if (const auto it = env_of.find(s.name); it != env_of.end()) {
      s.env = it->second;
      env_of.erase(it);
    }
    seqs.push_back(std::move(s));
  }
  if (!env_of.empty())
    throw UsageError("--env: no run named '" + env_of.begin()->first + "' among the inputs");
  nlohmann::json options{{"poses", a.poses}, {"camera", a.camera}, {"env", a.env},
                         {"models", ro.models.empty() ? convert::robotcar_default_models().string() : a.models},
                         {"extrinsics", ro.extrinsics.empty() ? convert::robotcar_default_extrinsics().string()
                                                              : a.extrinsics},
                         {"crop", a.crop}, {"lut", a.lut}};
  convert_and_report(std::move(seqs), "robotcar", a.output, a.pipe, std::move(options));
}

}  // namespace

void add_robotcar(CLI::App& app) {
  const auto info = convert::RobotCarReader({}).info();
  auto a = std::make_shared<RobotCarArgs>();
  CLI::App* cmd = app.add_subcommand(std::string(info.name),
                                     std::string(info.description) + " (" + std::string(info.doc) + ")");
  cmd->add_option("runs", a->runs, "RobotCar run folders (YYYY-MM-DD-HH-MM-SS)")->required();
  cmd->add_option("-o,--output", a->output, "output dataset folder")->required();
  cmd->add_option("--poses", a->poses,
                  "pose source: ins, vo, or vo+ins (VO shape fitted to the INS, INS velocity)")
      ->capture_default_str();
  cmd->add_option("--camera", a->camera, "camera: stereo/centre|left|right, mono_left|right|rear")
      ->check(CLI::IsMember({"stereo/centre", "stereo/left", "stereo/right", "mono_left", "mono_right",
                             "mono_rear"}))
      ->capture_default_str();
  cmd->add_option("--env", a->env,
                  "environment label: LABEL for all runs, or RUN=LABEL (repeatable); "
                  "default: the run's date-time");
  cmd->add_option("--models", a->models, "RobotCar SDK models folder (default: bundled copy)");
  cmd->add_option("--extrinsics", a->extrinsics, "RobotCar SDK extrinsics folder (default: bundled copy)");
  cmd->add_option("--crop", a->crop, "crop X,Y,W,H of the native image before resizing "
                                     "(the paper: 0,200,1280,760)");
  cmd->add_option("--lut", a->lut, "undistortion LUT (float64 u plane then v plane, SDK layout)");
  add_pipeline_options(cmd, a->pipe);
  cmd->callback([a] { run(*a); });
}

}  // namespace dgkit::tools::dgconvert
