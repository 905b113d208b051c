#!/bin/bash
# completion_check.sh TOOL_EXE COMPLETION_FILE: the generated bash completion offers, at every
# level of subcommands, each subcommand and each option that the tool's own --help lists (CLI11's
# help formatter, not the completion generator), and nothing that --help does not list; the file
# equals `TOOL --completion bash` (not stale). Prints one line per level checked.
set -u
export LC_ALL=C
exe=$1 file=$2
tool=${exe##*/}
fail() { echo "FAIL: $*" >&2; exit 1; }
cmp -s "$file" <("$exe" --completion bash) || fail "$file differs from '$tool --completion bash'"
. "$file" || fail "sourcing $file"
fn=$(complete -p "$tool" 2>/dev/null | sed -n 's/.*-F \([^ ]*\) .*/\1/p')
[ -n "$fn" ] || fail "$file registers no completion function for $tool"

offer() {  # offer WORD...: the candidates for the last word of "tool WORD...", sorted, one a line
  COMP_WORDS=("$tool" "$@")
  COMP_CWORD=$#
  COMPREPLY=()
  "$fn"
  printf '%s\n' "${COMPREPLY[@]}" | sort -u
}

levels=0
check() {  # check SUBCOMMAND...: one level (the tool itself when none)
  local help subs flags got sub
  help=$("$exe" "$@" --help) || fail "$tool $* --help"
  subs=$(printf '%s\n' "$help" | awk '/^Subcommands:/ {f = 1; next} /^$/ {f = 0} f && /^  [^ -]/ {print $1}' | sort -u)
  # option names: "  -o,--output TEXT ..." in any group; positionals have no dash
  flags=$(printf '%s\n' "$help" | sed -n 's/^  \(-[^ ]*\).*/\1/p' | tr ',' '\n' | sort -u)
  got=$(offer "$@" "")
  if [ -n "$subs" ]; then
    [ "$got" = "$subs" ] || fail "'$tool $* <TAB>' offers [$(echo $got)], --help lists subcommands [$(echo $subs)]"
  fi
  got=$(offer "$@" "-")
  [ "$got" = "$flags" ] || fail "'$tool $* -<TAB>' offers [$(echo $got)], --help lists options [$(echo $flags)]"
  # an option that --help shows with a type ("--map TEXT") takes the next word as its value: the
  # completion must not offer options there; after a flag it must
  local line names n kind
  while IFS= read -r line; do
    names=${line#  }; names=${names%% *}
    case $line in "  $names "[!\ ]*) kind=value ;; *) kind=flag ;; esac
    for n in ${names//,/ }; do
      got=$(offer "$@" "$n" "-")
      if [ $kind = flag ]; then
        [ "$got" = "$flags" ] || fail "'$tool $* $n -<TAB>': $n is a flag, yet options are not offered after it"
      else
        [ "$got" != "$flags" ] || fail "'$tool $* $n -<TAB>': $n takes a value, yet options are offered for it"
      fi
    done
  done < <(printf '%s\n' "$help" | grep '^  -')
  echo "ok: $tool${*:+ $*}: $(echo "$subs" | grep -c .) subcommands, $(echo "$flags" | grep -c .) options"
  levels=$((levels + 1))
  for sub in $subs; do
    check "$@" "$sub"
  done
}
check
echo "$tool: $levels levels"
