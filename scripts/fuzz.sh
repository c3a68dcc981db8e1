#!/usr/bin/env bash
# Runs the libFuzzer targets of a UNIAT_FUZZ build (fuzz/README.md), one
# after another with one job each, and prints one line per target:
#   fuzz <target>: <s> s, <executions> execs (<n>/s), cov <c> ft <f>, corpus <n> (<kB> kB), rss <MB> MB: ok
# A crash, sanitizer report, leak, timeout (-timeout) or out-of-memory
# (-rss_limit_mb, or one allocation beyond -malloc_limit_mb) ends that target
# with FAILED and the input kept under <build>/fuzz-artifacts/<target>/; the
# script then goes on with the next target and exits 1 at the end.
#
# usage: scripts/fuzz.sh BUILD SECONDS [--scratch] [TARGET...]
#   BUILD     the build folder (build-fuzz); its fuzz/<target>_fuzzer are run
#   SECONDS   -max_total_time of each target
#   --scratch new inputs go to a temporary folder, removed afterwards (make
#             test), instead of BUILD/fuzz-corpus/<target>, kept between runs
#   TARGET    names as in fuzz/corpus/ (default: all of them)
# Each target starts from its seeds fuzz/corpus/<target>/ (the shipped
# examples), its past crashes fuzz/regressions/<target>/, and the kept corpus.
# Options for libFuzzer can be added in FUZZ_FLAGS (e.g. "-max_len=65536").
set -euo pipefail
cd "$(dirname "$0")/.."

build=$1 seconds=$2
shift 2
scratch=0
if [[ ${1:-} == --scratch ]]; then scratch=1; shift; fi
targets=("$@")
if [[ ${#targets[@]} -eq 0 ]]; then
  for d in fuzz/corpus/*/; do targets+=("$(basename "$d")"); done
fi

# -timeout: one input may take 10 s (an honest input is parsed in ms);
# -rss_limit_mb / -malloc_limit_mb: inputs are at most max_len (32 kB), so a
# reader that allocates 256 MB at once trusts a count it has not seen.
flags=(-max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -malloc_limit_mb=256
       -max_len=32768 -print_final_stats=1)
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}

failed=()
for t in "${targets[@]}"; do
  bin=$build/fuzz/${t}_fuzzer
  if [[ ! -x $bin ]]; then echo "fuzz $t: no $bin (build it: make fuzz-build)"; failed+=("$t"); continue; fi
  if [[ $scratch -eq 1 ]]; then
    corpus=$(mktemp -d "${TMPDIR:-/tmp}/uniat-fuzz-corpus-$t.XXXXXX")
  else
    corpus=$build/fuzz-corpus/$t
    mkdir -p "$corpus"
  fi
  artifacts=$build/fuzz-artifacts/$t
  log=$build/fuzz-logs/$t.log
  mkdir -p "$artifacts" "$build/fuzz-logs"
  seeds=("fuzz/corpus/$t")
  [[ -d fuzz/regressions/$t ]] && seeds+=("fuzz/regressions/$t")
  dict=()
  [[ -f fuzz/dict/$t.dict ]] && dict=(-dict="fuzz/dict/$t.dict")
  start=$(date +%s)
  rc=0
  "$bin" "${flags[@]}" "${dict[@]}" ${FUZZ_FLAGS:-} -artifact_prefix="$artifacts/" \
    "$corpus" "${seeds[@]}" >"$log" 2>&1 || rc=$?
  elapsed=$(( $(date +%s) - start ))
  # The last status line: "#N DONE cov: C ft: F corp: n/SIZE lim: L exec/s: E rss: R"
  status=$(grep -E '^#[0-9]+' "$log" | tail -1 || true)
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  rss=$(sed -n 's/^stat::peak_rss_mb: *//p' "$log" | tail -1)
  cov=$(sed -n 's/.* cov: \([0-9]*\).*/\1/p' <<<"$status")
  ft=$(sed -n 's/.* ft: \([0-9]*\).*/\1/p' <<<"$status")
  corp=$(sed -n 's/.* corp: \([0-9]*\/[0-9]*[a-zA-Z]*\).*/\1/p' <<<"$status")
  if [[ $scratch -eq 1 ]]; then rm -rf "$corpus"; fi
  line="fuzz $t: ${elapsed} s, ${execs:-?} execs (${rate:-?}/s), cov ${cov:-?} ft ${ft:-?}, corpus ${corp:-?}, rss ${rss:-?} MB"
  if [[ $rc -eq 0 ]]; then
    echo "$line: ok"
  else
    what=$(grep -m1 -E 'ERROR: (AddressSanitizer|LeakSanitizer|libFuzzer)|runtime error:|SUMMARY:' "$log" || true)
    echo "$line: FAILED (exit $rc) ${what}"
    echo "  log: $log; input: $(ls -t "$artifacts" 2>/dev/null | head -1 | sed "s|^|$artifacts/|")"
    failed+=("$t")
  fi
done
# The last line in the plain "N passed, N failed" form CI reads.
echo "fuzz targets, ${seconds} s each: crash, leak, timeout and out-of-memory fail a target"
echo "fuzz: $(( ${#targets[@]} - ${#failed[@]} )) passed, ${#failed[@]} failed"
[[ ${#failed[@]} -eq 0 ]]
