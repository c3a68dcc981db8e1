#!/usr/bin/env bash
# docs/PLUGINS.md's walkthrough, literally: every ```sh block of the file is
# run in order by one bash (set -euo pipefail), every ```<lang> file=PATH
# block is written to $WORK/PATH at its place in the order; ```text blocks
# (expected output) and blocks without file= are not run. Then checks that
# the files written are the example plugin's (plugins/fisheye), that the
# plugin was built out of tree against the installed package, that it
# loaded and that the block adjusted.
#
#   walkthrough_test.sh DOC UNIAT_SRC UNIAT_BUILD
#
# WORK is a fresh temporary folder (removed when the test passes).
set -euo pipefail
doc=$1
export UNIAT_SRC=$2
export UNIAT_BUILD=$3
export WORK
WORK=$(mktemp -d "${TMPDIR:-/tmp}/uniat-walkthrough.XXXXXX")
unset UNIAT_PLUGIN_PATH
fail() {
  echo "walkthrough: $*" >&2
  echo "walkthrough: kept $WORK" >&2
  exit 1
}

script="$WORK/walkthrough.sh"
awk '
  BEGIN { print "set -euo pipefail"; print "set -x"; mode = "" }
  mode == "" && /^```sh[ \t]*$/ { mode = "sh"; blocks_sh++; next }
  mode == "" && /^```[^ ]* file=/ {
    path = $0; sub(/^```[^ ]* file=/, "", path); sub(/[ \t]*$/, "", path)
    mode = "file"; blocks_file++
    print "cat > \"$WORK/" path "\" <<'"'"'UNIAT_WALKTHROUGH_EOF'"'"'"
    next
  }
  mode == "" && /^```/ { mode = "other"; next }
  mode != "" && /^```[ \t]*$/ {
    if (mode == "file") print "UNIAT_WALKTHROUGH_EOF"
    mode = ""; next
  }
  mode == "sh" || mode == "file" { print }
  END {
    if (mode != "") { print "echo unterminated block >&2; exit 1" }
    printf "# %d sh blocks, %d file blocks\n", blocks_sh, blocks_file
  }
' "$doc" > "$script"
summary=$(tail -n 1 "$script")
echo "walkthrough: $doc: ${summary#\# }"
[[ "$summary" =~ ^#\ ([0-9]+)\ sh\ blocks,\ ([0-9]+)\ file ]] || fail "cannot count the blocks"
(( BASH_REMATCH[1] >= 6 )) || fail "expected at least 6 sh blocks, found ${BASH_REMATCH[1]}"
(( BASH_REMATCH[2] == 2 )) || fail "expected 2 file blocks, found ${BASH_REMATCH[2]}"

log="$WORK/walkthrough.log"
if ! (cd "$WORK" && bash "$script") > "$log" 2>&1; then
  cat "$log"
  fail "a command of the walkthrough failed"
fi
cat "$log"

# The files of the walkthrough are the example plugin's.
for f in CMakeLists.txt fisheye_model.cc; do
  cmp "$WORK/fisheye/$f" "$UNIAT_SRC/plugins/fisheye/$f" ||
    fail "docs/PLUGINS.md's fisheye/$f differs from plugins/fisheye/$f"
done
# Built out of tree against the installed package, by the installed uniat.
grep -q "^uniat_DIR:PATH=$WORK/prefix/.*cmake/uniat\$" "$WORK/fisheye/build/CMakeCache.txt" ||
  fail "the plugin was not configured against $WORK/prefix"
[[ -f "$WORK/prefix/include/uniat/models/generated_model.h" ]] || fail "headers not installed"
[[ -x "$WORK/prefix/bin/uniat" ]] || fail "uniat not installed"
# Loaded (step 4 and step 6) and adjusted (step 5).
n=$(grep -c '^F fisheye: fisheye camera, equidistant projection' "$log" || true)
(( n == 2 )) || fail "expected the fisheye model listed twice (--plugin, UNIAT_PLUGIN_PATH), got $n"
grep -q '^  F fisheye c \[iu\] default 1 fixed' "$log" || fail "no parameter lines"
grep -q 'Termination: CONVERGENCE' "$log" || fail "the adjustment did not converge"
grep -q '^check points: 6, RMSE' "$log" || fail "no check-point line"
[[ -f "$WORK/adjusted/report.json" ]] || fail "no report.json"
rm -rf "$WORK"
echo "walkthrough: ok"
