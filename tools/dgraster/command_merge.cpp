// dgraster merge: a set's index.csv and routemaps.json from its finished shards
// (dgraster batch --shard K/N, docs/dgraster.md).
#include <iostream>

#include "commands.hpp"
#include "common.hpp"

namespace dgkit::tools::dgraster {

void add_merge(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand("merge", "assemble index.csv of a set from its finished shards");
  auto dataset = std::make_shared<std::string>();
  auto name = std::make_shared<std::string>("default");
  cmd->add_option("--dataset", *dataset, "dgkit dataset folder")->required();
  cmd->add_option("--name", *name, "set name")->capture_default_str();
  cmd->callback([dataset, name] {
    const Dataset ds = read_dataset_poses(*dataset);
    const auto rep = rasterize::merge_shards(ds, *name);
    std::cout << "merged: " << rep.frames << " crops -> " << rep.index.string() << "\n";
  });
}

}  // namespace dgkit::tools::dgraster
