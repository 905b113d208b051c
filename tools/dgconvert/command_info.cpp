// dgconvert info DIR
#include <iostream>
#include <memory>

#include "../common/cli.hpp"
#include "commands.hpp"
#include "dgkit/core/dataset.hpp"
#include "dgkit/core/summary.hpp"

namespace dgkit::tools::dgconvert {

namespace {
struct InfoArgs {
  std::string dir;
  bool json = false;
};
}  // namespace

void add_info(CLI::App& app) {
  auto a = std::make_shared<InfoArgs>();
  CLI::App* cmd =
      app.add_subcommand("info", "summarise a dataset: sequences, frames, duration, distance, speeds, envs, QA");
  cmd->add_option("dataset", a->dir, "dataset folder")->required();
  cmd->add_flag("--json", a->json, "print the summary as JSON");
  cmd->callback([a] {
    ReadOptions ro;
    ro.verify_checksums = false;
    const DatasetSummary s = summarize(read_dataset(a->dir, ro));
    std::cout << (a->json ? summary_json(s) : summary_text(s));
  });
}

}  // namespace dgkit::tools::dgconvert
