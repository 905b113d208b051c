#pragma once
// What every dgkit tool shares at the argv layer: exit codes, error printing, provenance.
// Included only by tool sources (it pulls in CLI11).
#include <CLI/CLI.hpp>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <type_traits>

#include "dgkit/core/enum_table.hpp"

namespace dgkit::tools {

// Parses argv and runs the selected callback, mapping failures to the documented exit codes:
// 0 ok, 1 bad data (DataError), 2 bad arguments (CLI11 errors, UsageError), 3 internal error.
// `TOOL --completion bash` prints the tool's bash completion script instead (completion.hpp).
int run_app(CLI::App& app, int argc, char** argv);

// Says that the options field `field` (as a library's OptionError names it, e.g.
// "crop.size_px") is set by `flag`: run_app then reports "--size = 0: rule" instead of
// "crop.size_px = 0: rule". Call it where the flag is bound, next to the binding.
void name_flag(std::string_view field, std::string_view flag);

// The flag that sets field, or "" (name_flag).
std::string flag_for(std::string_view field);

// An option whose value is one of table's names, stored into target; --help lists the names
// and a wrong one is a usage error that lists them too ("--flag: expected a, b or c, got 'x'").
template <class E, std::size_t N>
CLI::Option* add_enum(CLI::App* app, const std::string& flag, E& target, const EnumTable<E, N>& table,
                      const std::string& help) {
  std::string names;
  for (const auto& n : table.names()) names += (names.empty() ? "" : "|") + n;
  // A name to the enum's value as CLI11 reads enums (the underlying integer); nothing else passes.
  const CLI::Validator to_value(
      [table](std::string& s) -> std::string {
        E v{};
        if (!table.parse(s, v)) return "expected " + table.choices() + ", got '" + s + "'";
        s = std::to_string(static_cast<std::underlying_type_t<E>>(v));
        return {};
      },
      "", "");
  return app->add_option(flag, target, help)
      ->transform(to_value)
      ->type_name("{" + names + "}")
      ->default_str(std::string(table.name(target)));
}

// {"dgkit_version", "command_line": [...], "options": options}
nlohmann::json provenance(const nlohmann::json& options);

// The argv given to run_app (for provenance).
const std::vector<std::string>& command_line();

// Writes text to path atomically, or to stdout when path is empty or "-".
void emit(const std::string& path, const std::string& text);

}  // namespace dgkit::tools
