#pragma once
// What the source subcommands (kitti, robotcar, carla) share at the argv layer: the pipeline options
// bound to flags once, --env/--origin parsing, reading the inputs, and the summary/QA report.
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "../common/cli.hpp"
#include "dgkit/convert/pipeline.hpp"

namespace dgkit::tools::dgconvert {

struct PipelineArgs {
  std::string origin;  // LAT,LON,ALT as given (recorded so in the provenance)
  bool json = false;
  bool no_progress = false;
  convert::ConvertOptions conv;  // --frame and the other pipeline flags bind here
};

// Binds --frame, --origin, --images, --width, --height, --strict, --gap-factor,
// --pose-tolerance, --max-pose-gap, --threads, --overwrite, --json, --no-progress, and names
// each ConvertOptions field's flag (tools::name_flag).
// kitti_mercator: also offer --frame kitti-mercator (the KITTI devkit's projection).
// images_may_be_dir: --images also takes a folder (CARLA recorder images, issue #3's flag);
// the command then moves it out of conv.images.
void add_pipeline_options(CLI::App* cmd, PipelineArgs& a, bool kitti_mercator = false, bool images_may_be_dir = false);

// Binds --env (LABEL or NAME=LABEL, repeatable) to env; help names the default.
void add_env_option(CLI::App* cmd, std::vector<std::string>& env, const std::string& help);

// The effective pipeline options (validated: OptionError) and their JSON for the provenance,
// written from ConvertOptions::output_fields (the recipe of a resumable run).
convert::ConvertOptions resolve_pipeline_options(const PipelineArgs& a);
nlohmann::json pipeline_options_json(const PipelineArgs& a);

// --env values: LABEL (for all inputs) or NAME=LABEL; an invalid label is an OptionError ("env").
struct EnvLabels {
  std::string all;                             // the bare LABEL, else the default given
  std::map<std::string, std::string> by_name;  // NAME=LABEL
};
EnvLabels parse_env_labels(const std::vector<std::string>& env, std::string default_label);

// Reads each input with read(input, env) (env: labels.all), then gives the sequence named NAME
// its NAME=LABEL label. A NAME that is no input's sequence is a UsageError ("no <noun> named").
std::vector<convert::SourceSequence> read_inputs(
    const std::vector<std::string>& inputs, EnvLabels labels, const std::string& noun,
    const std::function<convert::SourceSequence(const std::string& input, const std::string& env)>& read);

// Runs the pipeline and prints the QA findings (stderr) and the summary (stdout).
void convert_and_report(std::vector<convert::SourceSequence> seqs, const std::string& kind, const std::string& output,
                        const PipelineArgs& a, nlohmann::json options);

}  // namespace dgkit::tools::dgconvert
