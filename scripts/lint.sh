#!/usr/bin/env bash
# make lint: clang-tidy's readability-function-size over every source file of
# src/ and apps/ (the compile commands of BUILD), failing on any function
# longer than LINE_THRESHOLD lines (default 120; the house rule is ~80, see
# README "How the code is written"). One line per offender, then a count.
#
#   scripts/lint.sh BUILD [LINE_THRESHOLD]
set -euo pipefail
build=${1:?usage: scripts/lint.sh BUILD [LINE_THRESHOLD]}
threshold=${2:-120}
if [[ ! -f "$build/compile_commands.json" ]]; then
  echo "lint: no $build/compile_commands.json (configure first: make configure)" >&2
  exit 2
fi
config="{Checks: '-*,readability-function-size', CheckOptions: [{key: readability-function-size.LineThreshold, value: '$threshold'}]}"
mapfile -t files < <(git ls-files 'src/*.cc' 'apps/*.cc')
jobs=${JOBS:-2}
log=$(mktemp)
trap 'rm -f "$log"' EXIT
printf '%s\n' "${files[@]}" |
  xargs -P "$jobs" -n 4 clang-tidy -p "$build" --quiet "--config=$config" 2>/dev/null >"$log" || true
# "file:line:col: warning: function 'X' exceeds recommended size/complexity thresholds"
# followed by "note: N lines including whitespace and comments (threshold T)".
awk -v root="$PWD" '
  /warning: function .* exceeds recommended size/ {
    where = $1; sub(/:[0-9]+:$/, "", where); sub(root "/", "", where); fn = $0; sub(/.*function /, "", fn);
    sub(/ exceeds.*/, "", fn); pending = where " " fn; next }
  pending != "" && /note: [0-9]+ lines including/ {
    n = $0; sub(/.*note: /, "", n); sub(/ lines.*/, "", n);
    print pending ": " n " lines"; pending = ""; count++ }
  END { if (count > 0) { print count " function(s) over the threshold"; exit 1 } }
' "$log" && echo "lint: no function in src/ or apps/ over $threshold lines"
