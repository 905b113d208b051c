#include "completion.hpp"

#include <cctype>
#include <string_view>
#include <vector>

#include "dgkit/core/version.hpp"

namespace dgkit::tools {

namespace {

// What the script knows about one level of the command tree ("" is the tool itself,
// "plot/horizon" a nested subcommand).
struct Level {
  std::string path;
  std::vector<std::string> subcommands, options, valued;     // valued: options that take a value
  std::vector<std::pair<std::string, std::string>> choices;  // option -> space-separated values
};

// CLI::IsMember describes itself as "{a,b,c}" in the option's type name ("TEXT:{a,b,c}"); an
// option of add_enum (cli.hpp) is typed "{a|b|c}".
std::string member_values(const CLI::Option& o) {
  const std::string t = o.get_type_name();
  if (t.size() > 2 && t.front() == '{' && t.back() == '}' && t.find(":{") == std::string::npos) {
    std::string v = t.substr(1, t.size() - 2);
    for (char& c : v)
      if (c == '|') c = ' ';
    return v;
  }
  const auto open = t.rfind(":{"), close = t.rfind('}');
  if (open == std::string::npos || close == std::string::npos || close < open) return {};
  std::string v = t.substr(open + 2, close - open - 2);
  for (char& c : v)
    if (c == ',') c = ' ';
  return v;
}

bool visible(const CLI::Option& o) { return !o.get_group().empty() && !o.get_positional(); }

void collect(const CLI::App& app, const std::string& path, std::vector<Level>& out) {
  Level l;
  l.path = path;
  for (const CLI::Option* o : app.get_options()) {
    if (!visible(*o)) continue;
    std::vector<std::string> names;
    for (const auto& s : o->get_snames()) names.push_back("-" + s);
    for (const auto& s : o->get_lnames()) names.push_back("--" + s);
    const bool takes_value = o->get_expected_max() > 0;  // a flag expects none
    const std::string values = takes_value ? member_values(*o) : std::string();
    for (const auto& n : names) {
      l.options.push_back(n);
      if (takes_value) l.valued.push_back(n);
      if (!values.empty()) l.choices.emplace_back(n, values);
    }
  }
  std::vector<const CLI::App*> subs =
      app.get_subcommands([](const CLI::App* s) { return !s->get_group().empty() && !s->get_disabled(); });
  for (const CLI::App* s : subs) l.subcommands.push_back(s->get_name());
  out.push_back(std::move(l));
  for (const CLI::App* s : subs) collect(*s, path.empty() ? s->get_name() : path + "/" + s->get_name(), out);
}

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : " ") + x;
  return s;
}

// A bash identifier from the tool's name.
std::string ident(std::string_view name) {
  std::string s;
  for (char c : name) s += (std::isalnum(static_cast<unsigned char>(c)) ? c : '_');
  return s;
}

}  // namespace

std::string bash_completion(const CLI::App& app) {
  std::vector<Level> levels;
  collect(app, "", levels);
  const std::string name = app.get_name(), fn = "_dgkit_" + ident(name);
  std::string s;
  s += "# bash completion for " + name + " (dgkit " + kVersion + "), generated from its command-line\n";
  s += "# definition by '" + name + " --completion bash'. Do not edit.\n\n";
  // FN_level PATH: sets subs, opts, valued (space-separated) for one level of the tree.
  s += fn + "_level() {\n  case \"$1\" in\n";
  for (const auto& l : levels) {
    s += "    '" + l.path + "') subs='" + join(l.subcommands) + "'; opts='" + join(l.options) + "'; valued=' " +
         join(l.valued) + " ' ;;\n";
  }
  s += "    *) subs=''; opts=''; valued=' ' ;;\n  esac\n}\n\n";
  // FN_choices PATH OPTION: the allowed values of an option, if it has a fixed set.
  s += fn + "_choices() {\n  case \"$1 $2\" in\n";
  for (const auto& l : levels)
    for (const auto& [opt, values] : l.choices) s += "    '" + l.path + " " + opt + "') echo '" + values + "' ;;\n";
  s += "  esac\n}\n\n";
  s += fn +
       "() {\n"
       "  local cur=${COMP_WORDS[COMP_CWORD]} prev='' path='' subs opts valued skip=0 i w choices\n"
       "  COMPREPLY=()\n"
       "  " +
       fn +
       "_level ''\n"
       "  for ((i = 1; i < COMP_CWORD; i++)); do\n"
       "    w=${COMP_WORDS[i]}\n"
       "    if ((skip)); then skip=0; continue; fi\n"
       "    if [[ $valued == *\" $w \"* ]]; then skip=1; continue; fi\n"
       "    if [[ \" $subs \" == *\" $w \"* ]]; then\n"
       "      path=${path:+$path/}$w\n"
       "      " +
       fn +
       "_level \"$path\"\n"
       "    fi\n"
       "  done\n"
       "  ((COMP_CWORD > 0)) && prev=${COMP_WORDS[COMP_CWORD-1]}\n"
       "  if ((skip)); then\n"
       "    choices=$(" +
       fn +
       "_choices \"$path\" \"$prev\")\n"
       "    if [[ -n $choices ]]; then\n"
       "      COMPREPLY=($(compgen -W \"$choices\" -- \"$cur\"))\n"
       "    else\n"
       "      compopt -o filenames 2>/dev/null\n"
       "      COMPREPLY=($(compgen -f -- \"$cur\"))\n"
       "    fi\n"
       "    return 0\n"
       "  fi\n"
       "  if [[ $cur == -* ]]; then\n"
       "    COMPREPLY=($(compgen -W \"$opts\" -- \"$cur\"))\n"
       "    return 0\n"
       "  fi\n"
       "  COMPREPLY=($(compgen -W \"$subs\" -- \"$cur\"))\n"
       "  if ((${#COMPREPLY[@]} == 0)); then\n"
       "    compopt -o filenames 2>/dev/null\n"
       "    COMPREPLY=($(compgen -f -- \"$cur\"))\n"
       "  fi\n"
       "  return 0\n"
       "}\n"
       "complete -F " +
       fn + " " + name + "\n";
  return s;
}

}  // namespace dgkit::tools
