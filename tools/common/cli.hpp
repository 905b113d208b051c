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
#include "dgkit/core/error.hpp"
#include "dgkit/core/geodesy.hpp"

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

// add_option bound to an options field, with name_flag: the one place a field meets its flag.
template <class T>
CLI::Option* add_field(CLI::App* app, const std::string& flag, T& target, std::string_view field,
                       const std::string& help) {
  name_flag(field, flag.substr(flag.rfind(',') + 1));
  return app->add_option(flag, target, help);
}

// An option whose value is one of table's names (aliases included), given to use(value); --help
// lists the canonical names, and a wrong one is a usage error that lists them:
// "--dof = 'se2': expected se3, sim3, yaw or origin". table must outlive parsing.
template <class E, std::size_t N, class Use>
CLI::Option* add_enum_function(CLI::App* app, const std::string& flag, const EnumTable<E, N>& table, Use use,
                               const std::string& help) {
  const std::string shown = flag.substr(flag.rfind(',') + 1);
  std::string type;
  for (const auto& n : table.names()) type += (type.empty() ? "" : "|") + n;
  return app
      ->add_option_function<std::string>(
          flag,
          [&table, shown, use](const std::string& v) {
            E e{};
            if (!table.parse(v, e)) throw UsageError(shown + " = '" + v + "': expected " + table.choices());
            use(e);
          },
          help)
      ->type_name("{" + type + "}");
}

// The same stored into target (which must outlive parsing), its value the default shown.
template <class E, std::size_t N>
CLI::Option* add_enum(CLI::App* app, const std::string& flag, E& target, const EnumTable<E, N>& table,
                      const std::string& help) {
  return add_enum_function(
             app, flag, table, [&target](E e) { target = e; }, help)
      ->default_str(std::string(table.name(target)));
}

// The same for a repeatable option: every value given is appended to target.
template <class E, std::size_t N>
CLI::Option* add_enum(CLI::App* app, const std::string& flag, std::vector<E>& target, const EnumTable<E, N>& table,
                      const std::string& help) {
  const std::string shown = flag.substr(flag.rfind(',') + 1);
  std::string type;
  for (const auto& n : table.names()) type += (type.empty() ? "" : "|") + n;
  return app
      ->add_option_function<std::vector<std::string>>(
          flag,
          [&target, &table, shown](const std::vector<std::string>& vs) {
            for (const auto& v : vs) {
              E e{};
              if (!table.parse(v, e)) throw UsageError(shown + " = '" + v + "': expected " + table.choices());
              target.push_back(e);
            }
          },
          help)
      ->type_name("{" + type + "}");
}

// The one output-format vocabulary of every tool: text (what a person reads; "table" is an
// alias), json, csv, md (Markdown), latex.
enum class Format { kText, kJson, kCsv, kMarkdown, kLatex };
inline constexpr auto kFormatNames = make_enum_table<Format>({{Format::kText, "text"},
                                                              {Format::kJson, "json"},
                                                              {Format::kCsv, "csv"},
                                                              {Format::kMarkdown, "md"},
                                                              {Format::kLatex, "latex"},
                                                              {Format::kText, "table"}});

// --format, restricted to choices (target's value is the default), and --json as the
// shorthand of --format json when json is a choice. Any other value is a usage error listing
// the choices.
void add_format(CLI::App* app, Format& target, const std::vector<Format>& choices);

// A flag's "LAT,LON[,ALT]" value (core's parse_lat_lon); a UsageError naming the flag otherwise.
GeoPoint parse_lat_lon_flag(const std::string& flag, const std::string& value, LatLonAlt alt = LatLonAlt::kOptional);

// value as n (or n_alt, when not 0) comma-separated finite numbers ("0.25,0.5"); a UsageError
// naming the flag otherwise.
std::vector<double> parse_numbers(const std::string& flag, const std::string& value, std::size_t n,
                                  std::size_t n_alt = 0);

// {"dgkit_version", "command_line": [...], "options": options}
nlohmann::json provenance(const nlohmann::json& options);

// The argv given to run_app (for provenance).
const std::vector<std::string>& command_line();

// Writes text to path atomically, or to stdout when path is empty or "-".
void emit(const std::string& path, const std::string& text);

}  // namespace dgkit::tools
