// dgconvert comma2k19 SEGMENT... -o OUT
#include <memory>

#include "commands.hpp"
#include "dgkit/convert/comma2k19.hpp"
#include "source_command.hpp"

namespace dgkit::tools::dgconvert {

namespace {

struct Comma2k19Args {
  std::vector<std::string> segments;
  std::string output;
  std::vector<std::string> env;  // LABEL for all, or SEQUENCE=LABEL
  convert::Comma2k19Options opts;
  PipelineArgs pipe;
};

void run(Comma2k19Args a) {
  auto seqs = read_inputs(a.segments, parse_env_labels(a.env, ""), "segment",
                          [&](const std::string& segment, const std::string& env) {
                            convert::Comma2k19Options o = a.opts;
                            o.env = env;
                            return convert::Comma2k19Reader(o).read(segment);
                          });
  nlohmann::json intrinsics = nlohmann::json::array();
  for (const auto& s : a.segments) {
    const auto f = convert::Comma2k19Reader(a.opts).intrinsics_file(s);
    intrinsics.push_back(f.empty() ? "published" : f.string());
  }
  nlohmann::json options{{"env", a.env},
                         {"env_by", std::string(convert::kComma2k19EnvByNames.name(a.opts.env_by))},
                         {"mount", std::string(convert::kComma2k19MountNames.name(a.opts.mount))},
                         {"intrinsics", a.opts.intrinsics.string()},
                         {"intrinsics_effective", intrinsics}};
  convert_and_report(std::move(seqs), "comma2k19", a.output, a.pipe, std::move(options));
}

}  // namespace

void add_comma2k19(CLI::App& app) {
  const auto info = convert::Comma2k19Reader({}).info();
  auto a = std::make_shared<Comma2k19Args>();
  CLI::App* cmd =
      app.add_subcommand(std::string(info.name), std::string(info.description) + " (" + std::string(info.doc) + ")");
  cmd->add_option("segments", a->segments, "segment folders (Chunk_N/DONGLE|ROUTE_TIME/N, holding video.hevc)")
      ->required();
  cmd->add_option("-o,--output", a->output, "output dataset folder")->required();
  add_enum(cmd, "--env-by", a->opts.env_by, convert::kComma2k19EnvByNames,
           "environment of a segment: its car (rav4, civic, else the dongle id) or its chunk (chunkN)");
  name_flag("env_by", "--env-by");
  add_enum(cmd, "--mount", a->opts.mount, convert::kComma2k19MountNames,
           "vehicle attitude from the camera's: turned to the direction of travel (velocity) or none");
  name_flag("mount", "--mount");
  cmd->add_option("--intrinsics", a->opts.intrinsics,
                  "camera_intrinsics.txt (default: found in the segment or up to 4 folders above it, else the "
                  "published matrix)");
  name_flag("intrinsics", "--intrinsics");
  add_env_option(cmd, a->env,
                 "environment label: LABEL for all segments, or SEQUENCE=LABEL (repeatable); default: by --env-by");
  add_pipeline_options(cmd, a->pipe);
  cmd->callback([a] { run(*a); });
}

}  // namespace dgkit::tools::dgconvert
