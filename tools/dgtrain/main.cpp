// dgtrain: train the paper's method and its baselines on a dgkit dataset (docs/dgtrain.md).
//   dgtrain <method> --dataset DIR -o RUN_DIR [--preset NAME] [--config FILE] [--steps N] ...
//   dgtrain predict --model RUN_DIR/model.pt --dataset DIR -o PRED.csv
//   dgtrain info CKPT
//   dgtrain samples ...
#include "../common/cli.hpp"
#include "commands.hpp"
#include "dgkit/core/version.hpp"
#include "dgkit/train/train.hpp"

namespace dgkit::tools::dgtrain {

int main(int argc, char** argv) {
  train::init_runtime(0);
  CLI::App app{"dgtrain: train trajectory generators for domain generalisation (docs/dgtrain.md)", "dgtrain"};
  app.set_version_flag("--version", kVersion);
  for (const auto& m : train::methods()) add_method(app, m);
  add_predict(app);
  add_info(app);
  add_samples(app);
  app.require_subcommand(1);
  return run_app(app, argc, argv);
}

}  // namespace dgkit::tools::dgtrain

int main(int argc, char** argv) { return dgkit::tools::dgtrain::main(argc, argv); }
