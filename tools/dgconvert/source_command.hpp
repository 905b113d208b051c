#pragma once
// What the source subcommands (kitti, robotcar, carla) share at the argv layer: the pipeline options
// bound to flags once, --env/--origin parsing, and the summary/QA report.
#include <map>
#include <string>
#include <vector>

#include "../common/cli.hpp"
#include "dgkit/convert/pipeline.hpp"

namespace dgkit::tools::dgconvert {

struct PipelineArgs {
  std::string frame = "enu";
  std::string origin;  // LAT,LON,ALT
  bool json = false;
  bool no_progress = false;
  convert::ConvertOptions conv;
};

// Binds --frame, --origin, --images, --width, --height, --strict, --gap-factor,
// --pose-tolerance, --max-pose-gap, --threads, --overwrite, --json, --no-progress.
// kitti_mercator: also offer --frame kitti-mercator (the KITTI devkit's projection).
// images_may_be_dir: --images also takes a folder (CARLA recorder images, issue #3's flag);
// the command then moves it out of conv.images.
void add_pipeline_options(CLI::App* cmd, PipelineArgs& a, bool kitti_mercator = false,
                          bool images_may_be_dir = false);

// The effective pipeline options (validated) and their JSON for the provenance.
convert::ConvertOptions resolve_pipeline_options(const PipelineArgs& a);
nlohmann::json pipeline_options_json(const PipelineArgs& a);

// --env values: LABEL (for all inputs) or NAME=LABEL. Returns the per-name labels and sets
// default_label when a bare LABEL is given.
std::map<std::string, std::string> parse_env_labels(const std::vector<std::string>& env,
                                                    std::string& default_label);

// Runs the pipeline and prints the QA findings (stderr) and the summary (stdout).
void convert_and_report(std::vector<convert::SourceSequence> seqs, const std::string& kind,
                        const std::string& output, const PipelineArgs& a, nlohmann::json options);

}  // namespace dgkit::tools::dgconvert
