#pragma once
// dgsynth's one command: a map and a style in, a raw log of that domain's format out
// (docs/dgsynth.md). Setup binds the flags to Args; run_generate does the work.
#include <CLI/CLI.hpp>
#include <cstdint>
#include <string>

#include "../common/cli.hpp"
#include "dgkit/synth/recipe.hpp"

namespace dgkit::tools::dgsynth {

// The request's fields are bound to their flags directly (defaults written once, in
// synth::GenerateRequest); only what needs parsing first is kept as text here.
struct Args {
  synth::GenerateRequest req;
  std::string output;
  std::string route_from, route_to, origin;  // LAT,LON[,ALT]; empty: the request's default
  std::string noise = "on", side;            // on|off; left|right (empty: the format's default)
  std::string light_cycle = "12,3,12";       // GREEN,AMBER,RED (s)
  Format format = Format::kText;             // summary: text or json
};

void add_generate(CLI::App& app, Args& a);
// Returns the process exit code (0).
int run_generate(const Args& a);

}  // namespace dgkit::tools::dgsynth
