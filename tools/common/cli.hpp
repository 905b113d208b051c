#pragma once
// What every dgkit tool shares at the argv layer: exit codes, error printing, provenance.
// Included only by tool sources (it pulls in CLI11).
#include <CLI/CLI.hpp>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>

namespace dgkit::tools {

// Parses argv and runs the selected callback, mapping failures to the documented exit codes:
// 0 ok, 1 bad data (DataError), 2 bad arguments (CLI11 errors, UsageError), 3 internal error.
// `TOOL --completion bash` prints the tool's bash completion script instead (completion.hpp).
int run_app(CLI::App& app, int argc, char** argv);

// {"dgkit_version", "command_line": [...], "options": options}
nlohmann::json provenance(const nlohmann::json& options);

// The argv given to run_app (for provenance).
const std::vector<std::string>& command_line();

// Writes text to path atomically, or to stdout when path is empty or "-".
void emit(const std::string& path, const std::string& text);

}  // namespace dgkit::tools
