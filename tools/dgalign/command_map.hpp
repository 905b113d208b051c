#pragma once
// `dgalign map`: ICP of a dataset's trajectories onto the OSM roads; writes the corrected
// poses as a new pose set of the dataset (docs/dgalign.md#dgalign-map).
#include <CLI/CLI.hpp>
#include <string>

#include "../common/cli.hpp"
#include "../common/map_cli.hpp"

#include "dgkit/align/map.hpp"

namespace dgkit::tools::dgalign {

// Registers the subcommand; setup (the CLI11 option binding) only, work in run_map.
void add_map(CLI::App& app);

struct AlignMapArgs {
  std::string dataset;
  tools::MapArgs map;  // --map, --strict-map, --map-cache: as every tool that reads a map
  align::MapAlignOptions opts;
  std::string name = "icp";       // the pose set: DATASET/poses/<name>/
  Format format = Format::kText;  // text or json
  bool dry_run = false;
};
// Text or JSON report of a finished run (exposed for tests); written: the pose set was stored.
std::string render_map(const AlignMapArgs& a, const align::MapAlignReport& r, bool written);

}  // namespace dgkit::tools::dgalign
