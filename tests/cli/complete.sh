#!/bin/bash
# complete.sh DIR TOOL WORD...: sources DIR/TOOL (a generated completion), completes the
# command line "TOOL WORD..." at its last word and prints the candidates sorted, on one line.
set -u
export LC_ALL=C
dir=$1 tool=$2
shift 2
. "$dir/$tool" || exit 1
fn=$(complete -p "$tool" | sed -n 's/.*-F \([^ ]*\) .*/\1/p')
[ -n "$fn" ] || { echo "no completion function for $tool" >&2; exit 1; }
COMP_WORDS=("$tool" "$@")
COMP_CWORD=$#
COMPREPLY=()
"$fn"
printf '%s\n' "${COMPREPLY[@]}" | sort | tr '\n' ' ' | sed 's/ $//'
echo
