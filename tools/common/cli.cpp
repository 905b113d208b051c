#include "cli.hpp"

#include "completion.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>

#include "dgkit/core/error.hpp"
#include "dgkit/core/fs.hpp"
#include "dgkit/core/text.hpp"
#include "dgkit/core/version.hpp"

namespace dgkit::tools {

namespace {
std::vector<std::string> g_argv;

std::map<std::string, std::string, std::less<>>& flag_names() {
  static std::map<std::string, std::string, std::less<>> m;
  return m;
}
}  // namespace

void name_flag(std::string_view field, std::string_view flag) { flag_names()[std::string(field)] = flag; }

std::string flag_for(std::string_view field) {
  const auto it = flag_names().find(field);
  return it == flag_names().end() ? std::string() : it->second;
}

const std::vector<std::string>& command_line() { return g_argv; }

nlohmann::json provenance(const nlohmann::json& options) {
  return {{"dgkit_version", kVersion}, {"command_line", g_argv}, {"options", options}};
}

void emit(const std::string& path, const std::string& text) {
  if (path.empty() || path == "-") {
    std::fwrite(text.data(), 1, text.size(), stdout);
    std::fflush(stdout);
  } else {
    write_file_atomic(path, text);
  }
}

void add_format(CLI::App* app, Format& target, const std::vector<Format>& choices) {
  std::string names, listed;
  for (std::size_t i = 0; i < choices.size(); ++i) {
    const std::string n(kFormatNames.name(choices[i]));
    names += (i ? "|" : "") + n;
    listed += (i == 0 ? "" : i + 1 == choices.size() ? " or " : ", ") + n;
  }
  app->add_option_function<std::string>(
         "--format",
         [&target, choices, listed](const std::string& v) {
           Format f = Format::kText;
           if (!kFormatNames.parse(v, f) || std::find(choices.begin(), choices.end(), f) == choices.end())
             throw UsageError("--format = '" + v + "': expected " + listed);
           target = f;
         },
         "output format: " + listed)
      ->type_name("{" + names + "}")
      ->default_str(std::string(kFormatNames.name(target)));
  if (std::find(choices.begin(), choices.end(), Format::kJson) != choices.end())
    app->add_flag_callback(
        "--json", [&target] { target = Format::kJson; }, "same as --format json");
}

GeoPoint parse_lat_lon_flag(const std::string& flag, const std::string& value, LatLonAlt alt) {
  GeoPoint g;
  std::string why;
  if (!parse_lat_lon(value, g, alt, &why)) throw UsageError(flag + ": " + why + ", got '" + value + "'");
  return g;
}

std::vector<double> parse_numbers(const std::string& flag, const std::string& value, std::size_t n, std::size_t n_alt) {
  std::vector<double> out;
  for (const auto& p : text::split(value, ',')) {
    double v;
    if (!text::parse_double(text::trim(p), v) || !std::isfinite(v)) {
      out.clear();
      break;
    }
    out.push_back(v);
  }
  if (out.size() != n && (n_alt == 0 || out.size() != n_alt))
    throw UsageError(flag + ": expected " + std::to_string(n) + (n_alt ? " or " + std::to_string(n_alt) : "") +
                     " comma-separated numbers, got '" + value + "'");
  return out;
}

int run_app(CLI::App& app, int argc, char** argv) {
  g_argv.assign(argv, argv + argc);
  const std::string name = app.get_name();
  try {
    // The command line is recorded in JSON (manifests, run configs, reports), which holds
    // text, not arbitrary bytes: refuse what JSON cannot hold rather than fail half-way.
    for (int i = 1; i < argc; ++i) {
      const std::string_view a(argv[i]);
      if (!text::is_printable(a))
        throw UsageError("argument " + std::to_string(i) + " ('" + text::printable(a) +
                         "') is not printable UTF-8 text; dgkit records its command line in JSON "
                         "(rename the path or reach it through a symlink with a UTF-8 name)");
    }
    // `TOOL --completion bash`: the completion script of this very definition (hidden from
    // --help; the build generates and installs it, tools/CMakeLists.txt).
    if (argc >= 2 && std::string_view(argv[1]) == "--completion") {
      if (argc != 3 || std::string_view(argv[2]) != "bash")
        throw UsageError("--completion: give the shell, and only bash is supported ('" + name + " --completion bash')");
      std::cout << bash_completion(app);
      return 0;
    }
    app.parse(argc, argv);
    return 0;
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << name << ": error: " << e.what() << "\n(run '" << name << " --help' for usage)\n";
    return static_cast<int>(ExitCode::kUsage);
  } catch (const OptionError& e) {
    const std::string flag = flag_for(e.field());
    std::cerr << name << ": error: " << (flag.empty() ? std::string(e.what()) : std::string(flag).append(e.rest()))
              << "\n";
    return static_cast<int>(ExitCode::kUsage);
  } catch (const UsageError& e) {
    std::cerr << name << ": error: " << e.what() << "\n";
    return static_cast<int>(ExitCode::kUsage);
  } catch (const DataError& e) {
    std::cerr << name << ": error: " << e.what() << "\n";
    return static_cast<int>(ExitCode::kData);
  } catch (const std::exception& e) {
    std::cerr << name << ": internal error: " << text::printable(e.what()) << "\n";
    return 3;
  }
}

}  // namespace dgkit::tools
