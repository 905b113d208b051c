// dgconvert carla LOG... -o OUT
#include <memory>

#include "commands.hpp"
#include "dgkit/convert/carla.hpp"
#include "dgkit/core/error.hpp"
#include "dgkit/core/text.hpp"
#include "source_command.hpp"

namespace dgkit::tools::dgconvert {

namespace {

struct CarlaArgs {
  std::vector<std::string> logs;
  std::string output;
  std::vector<std::string> env;  // LABEL for all, or NAME=LABEL
  std::string images, xodr, georef;
  double fps = 20.0;
  PipelineArgs pipe;
};

void run(CarlaArgs a) {
  // `--images DIR` (issue #3's spelling) is the recorder's image folder, like --image-dir.
  if (a.pipe.conv.images != "copy" && a.pipe.conv.images != "reference") {
    if (!a.images.empty() && a.images != a.pipe.conv.images)
      throw UsageError("--images " + a.pipe.conv.images + " and --image-dir " + a.images +
                       ": give the recorder's image folder once");
    a.images = a.pipe.conv.images;
    a.pipe.conv.images = "copy";
  }
  convert::CarlaOptions co;
  co.fps = a.fps;
  throw_if_invalid(co.check());
  if (!a.xodr.empty() && !a.georef.empty()) throw UsageError("--xodr and --georef: give one of them");
  co.image_dir = a.images;
  if (!a.georef.empty()) co.georef = parse_lat_lon_flag("--georef", a.georef);
  if (!a.xodr.empty()) co.georef = convert::read_xodr_georeference(a.xodr);
  EnvLabels env = parse_env_labels(a.env, "");  // default: the recorder's map name, or "carla"
  if (a.logs.size() > 1 && !a.images.empty())
    for (const auto& l : a.logs)
      if (std::filesystem::is_regular_file(l))
        throw UsageError("--image-dir pairs one folder with one recorder file; give one .log per run");
  (void)resolve_pipeline_options(a.pipe);
  auto seqs = read_inputs(a.logs, std::move(env), "input", [&](const std::string& log, const std::string& label) {
    co.env = label;
    return convert::CarlaReader(co).read(log);
  });
  nlohmann::json options{{"env", a.env},   {"images_dir", a.images},
                         {"xodr", a.xodr}, {"georef", a.georef},
                         {"fps", a.fps},   {"georef_effective", {co.georef.lat, co.georef.lon, co.georef.alt}}};
  convert_and_report(std::move(seqs), "carla", a.output, a.pipe, std::move(options));
}

}  // namespace

void add_carla(CLI::App& app) {
  const auto info = convert::CarlaReader({}).info();
  auto a = std::make_shared<CarlaArgs>();
  CLI::App* cmd =
      app.add_subcommand(std::string(info.name), std::string(info.description) + " (" + std::string(info.doc) + ")");
  cmd->add_option("logs", a->logs, "measurement folders (holding measurements/) or recorder .log files")->required();
  cmd->add_option("-o,--output", a->output, "output dataset folder")->required();
  cmd->add_option("--image-dir", a->images, "recorder input: folder of frame-numbered images (NNNN.png|jpg)");
  name_flag("image_dir", "--image-dir");
  cmd->add_option("--fps", a->fps, "measurement folders: frame rate of the NNNN numbering (Hz)")->capture_default_str();
  name_flag("fps", "--fps");
  cmd->add_option("--xodr", a->xodr, "OpenDRIVE map whose <geoReference> places the map on the globe");
  cmd->add_option("--georef", a->georef, "map georeference LAT,LON[,ALT] (default 0,0,0 as CARLA)");
  name_flag("georef", "--georef");
  add_env_option(cmd, a->env,
                 "environment label: LABEL for all inputs, or NAME=LABEL (repeatable); default: the recorder's map "
                 "name, or 'carla'");
  add_pipeline_options(cmd, a->pipe, /*kitti_mercator=*/false, /*images_may_be_dir=*/true);
  cmd->callback([a] { run(*a); });
}

}  // namespace dgkit::tools::dgconvert
