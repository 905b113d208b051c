// dgeval: score trajectory predictions on a dgkit dataset (docs/dgeval.md).
//   dgeval ade --dataset DIR --pred PRED.csv [--by env|sequence] [--format table|json|csv]   (command_ade.cpp)
//   dgeval --ade --dataset DIR --baseline cv   (the same, as a top-level mode)
//   dgeval predict --baseline cv --dataset DIR -o PRED.csv   (command_predict.cpp)
//   dgeval compare METHOD,DATASET,PRED.csv... [--metric ade] [--format text|md|csv|json|latex]   (command_compare.cpp)
//   dgeval plot horizon|domains|gap|overlay|diagnostics ... -o FILE.png   (command_plot.cpp)
//   dgeval report METHOD,DATASET,PRED.csv[,CONFIG.json]... -o report.html   (command_report.cpp)
//   dgeval diagnose --dataset DIR... [--format text|json|csv]   (command_diagnose.cpp)
//   dgeval view --dataset DIR METHOD=PRED.csv... -o VIEW [--mcap FILE.mcap]   (command_view.cpp)
#include <memory>

#include "../common/cli.hpp"
#include "commands.hpp"
#include "dgkit/core/error.hpp"
#include "dgkit/core/version.hpp"

namespace dgkit::tools::dgeval {

int main(int argc, char** argv) {
  CLI::App app{"dgeval: score trajectory predictions against dgkit ground-truth futures", "dgeval"};
  app.set_version_flag("--version", kVersion);
  auto ade = std::make_shared<bool>(false);
  auto a = std::make_shared<AdeArgs>();
  app.add_flag("--ade", *ade, "ADE/FDE and longitudinal/lateral error of --pred or --baseline (as 'dgeval ade')");
  add_ade_options(&app, a.get());
  add_ade(app);
  add_compare(app);
  add_plot(app);
  add_report(app);
  add_diagnose(app);
  add_predict(app);
  add_view(app);
  app.require_subcommand(0, 1);
  app.final_callback([ade, a, &app] {
    if (!app.get_subcommands().empty()) return;
    if (!*ade) throw UsageError("nothing to do: give --ade (or a subcommand; see --help)");
    if (a->dataset.empty()) throw UsageError("--ade needs --dataset DIR");
    run_ade(*a, "--ade");
  });
  return run_app(app, argc, argv);
}

}  // namespace dgkit::tools::dgeval

int main(int argc, char** argv) { return dgkit::tools::dgeval::main(argc, argv); }
