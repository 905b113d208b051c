// dgconvert kitti DRIVE... -o OUT
#include <memory>

#include "commands.hpp"
#include "dgkit/convert/kitti.hpp"
#include "source_command.hpp"

namespace dgkit::tools::dgconvert {

namespace {

struct KittiArgs {
  std::vector<std::string> drives;
  std::string output;
  std::string camera = "image_02";
  std::vector<std::string> env;  // LABEL for all, or DRIVE=LABEL
  PipelineArgs pipe;
};

void run(const KittiArgs& a) {
  convert::KittiOptions ko;
  ko.camera = a.camera;
  auto seqs = read_inputs(a.drives, parse_env_labels(a.env, "kitti"), "drive",
                          [&](const std::string& drive, const std::string& env) {
                            ko.env = env;
                            return convert::KittiReader(ko).read(drive);
                          });
  convert_and_report(std::move(seqs), "kitti", a.output, a.pipe, nlohmann::json{{"camera", a.camera}, {"env", a.env}});
}

}  // namespace

void add_kitti(CLI::App& app) {
  const convert::KittiReader probe({});
  const auto info = probe.info();
  auto a = std::make_shared<KittiArgs>();
  CLI::App* cmd =
      app.add_subcommand(std::string(info.name), std::string(info.description) + " (" + std::string(info.doc) + ")");
  cmd->add_option("drives", a->drives, "KITTI raw drive folders (<date>_drive_NNNN_sync)")->required();
  cmd->add_option("-o,--output", a->output, "output dataset folder")->required();
  cmd->add_option("--camera", a->camera, "camera folder")
      ->check(CLI::IsMember(std::vector<std::string>(convert::kKittiCameras.begin(), convert::kKittiCameras.end())))
      ->capture_default_str();
  name_flag("camera", "--camera");
  add_env_option(cmd, a->env, "environment label: LABEL for all drives, or DRIVE=LABEL (repeatable); default 'kitti'");
  add_pipeline_options(cmd, a->pipe, /*kitti_mercator=*/true);
  cmd->callback([a] { run(*a); });
}

}  // namespace dgkit::tools::dgconvert
