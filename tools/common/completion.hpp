#pragma once
// Shell completion generated from a tool's CLI11 definition, so it cannot drift from the
// options the tool really parses. `TOOL --completion bash` prints the script (run_app handles
// it before parsing); the build writes one per tool and installs it into
// share/bash-completion/completions/ (tools/CMakeLists.txt).
#include <CLI/CLI.hpp>
#include <string>

namespace dgkit::tools {

// A bash script that completes every visible subcommand (nested ones too) and, at each level,
// its options; after an option that takes a value it offers the value's allowed set
// (CLI::IsMember) or file names. Hidden options and subcommands (group "") are left out.
std::string bash_completion(const CLI::App& app);

}  // namespace dgkit::tools
