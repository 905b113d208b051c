#pragma once
// dgsynth's one command: a map and a style in, a raw log of that domain's format out
// (docs/dgsynth.md). Setup binds the flags to Args; run_generate does the work.
#include <CLI/CLI.hpp>
#include <cstdint>
#include <string>

#include "../common/cli.hpp"

namespace dgkit::tools::dgsynth {

struct Args {
  std::string map, style, output;
  std::int64_t frames = 0;
  std::uint64_t seed = 1;
  int width = 0, height = 0;     // render size; 0: from --scale / the style's camera
  double scale = 0.0;            // 0: native
  double rate = 0.0;             // 0: the format's default
  std::string route_from, route_to, origin, env, name, start, noise = "on", side;
  double speed = 10.0, lateral_noise = 0.15, stop_probability = 0.3;
  Format format = Format::kText;  // summary: text or json
};

void add_generate(CLI::App& app, Args& a);
// Returns the process exit code (0).
int run_generate(const Args& a);

}  // namespace dgkit::tools::dgsynth
