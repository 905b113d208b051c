// dgtrain info CKPT: a checkpoint's metadata as JSON.
#include <iostream>

#include "../common/cli.hpp"
#include "commands.hpp"
#include "dgkit/train/train.hpp"

namespace dgkit::tools::dgtrain {

void add_info(CLI::App& app) {
  CLI::App* c = app.add_subcommand("info", "print a checkpoint's metadata (JSON): method, stage, options, data hash");
  auto f = std::make_shared<std::string>();
  c->add_option("checkpoint", *f, "a .pt file of a run")->required();
  c->callback([f] { std::cout << train::checkpoint_meta(*f) << "\n"; });
}

}  // namespace dgkit::tools::dgtrain
