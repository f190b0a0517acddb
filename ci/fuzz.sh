#!/usr/bin/env bash
# Builds every libFuzzer target (clang, -fsanitize=fuzzer,address,undefined) in build/asan and
# runs each for a fixed time. Targets are discovered from the build system: every target named
# fuzz_* (declared with exo_add_fuzzer in tests/fuzz/*.cmake, whoever wrote it).
#
# Usage: ci/fuzz.sh [seconds per target, default 30] [target-name-regex, default .]
#   EXO_FUZZ_JOBS   build parallelism and fuzzers run side by side (default 2)
# Seed corpus: tests/fuzz/corpus/<name without fuzz_>/ (or its longest '_' prefix that exists);
# new inputs go to build/asan/corpus/<name>/, crashes to build/asan/artifacts/<name>/.
# Exit status: non-zero if any target crashed or failed to build.
set -euo pipefail
cd "$(dirname "$0")/.."
SECS="${1:-30}"
FILTER="${2:-.}"
JOBS="${EXO_FUZZ_JOBS:-2}"
# The asan preset (clang, ASan+UBSan, -fsanitize=fuzzer-no-link, EXO_BUILD_FUZZ=ON) is the tree
# ci/sanitize.sh builds the unit tests in, so in CI the libraries are compiled once for both.
B=build/asan
mkdir -p build
cmake --preset asan >"$B.fuzz-configure.log" 2>&1 || { cat "$B.fuzz-configure.log"; exit 1; }

mapfile -t targets < <(ninja -C "$B" -t targets all | sed -n 's/^\(fuzz_[A-Za-z0-9_]*\): .*/\1/p' |
                       sort -u | grep -E "$FILTER" || true)
if [ "${#targets[@]}" -eq 0 ]; then
  echo "no fuzz_* targets found" >&2
  exit 1
fi
echo "fuzz targets: ${targets[*]}"

# Build every target first (one ninja run shares the libraries), then run them JOBS at a time:
# each fuzzer is one single-threaded process, so on 2 cores two run side by side in the time of one.
status=0
declare -a summary
if ! cmake --build "$B" --target "${targets[@]}" -j "$JOBS" >"$B/fuzz.build.log" 2>&1; then
  echo "BUILD FAILED (see $B/fuzz.build.log)"; grep -m20 -E "error|FAILED" "$B/fuzz.build.log"
  exit 1
fi

run_target() {  # run_target <target>: writes $B/<t>.fuzz.log and $B/<t>.fuzz.rc
  local t="$1" exe name seed probe work art rc=0
  exe=$(find "$B" -type f -name "$t" -perm -u+x | head -1)
  name=${t#fuzz_}
  seed=""
  probe=$name
  while [ -n "$probe" ]; do
    if [ -d "tests/fuzz/corpus/$probe" ]; then seed="tests/fuzz/corpus/$probe"; break; fi
    [[ "$probe" == *_* ]] || break
    probe=${probe%_*}
  done
  work="$B/corpus/$t"; art="$B/artifacts/$t"
  mkdir -p "$work" "$art"
  rm -f "$B/$t.fuzz.rc"  # a result left by an earlier run must not stand in for this one
  echo "== $t for ${SECS}s (seed: ${seed:-none})"
  # -rss_limit_mb guards against memory blowups; -max_len covers the largest real config file.
  "$exe" "$work" ${seed:+"$seed"} -max_total_time="$SECS" -max_len=16384 -rss_limit_mb=2048 \
    -timeout=10 -print_final_stats=1 -artifact_prefix="$art/" >"$B/$t.fuzz.log" 2>&1 || rc=$?
  echo "$rc" >"$B/$t.fuzz.rc"
}

for t in "${targets[@]}"; do
  while (( $(jobs -rp | wc -l) >= JOBS )); do wait -n || true; done
  run_target "$t" &
done
wait

for t in "${targets[@]}"; do
  work="$B/corpus/$t"; art="$B/artifacts/$t"
  if [[ "$(cat "$B/$t.fuzz.rc" 2>/dev/null)" == 0 ]]; then
    runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$B/$t.fuzz.log")
    cov=$(grep -o 'cov: [0-9]*' "$B/$t.fuzz.log" | tail -1)
    summary+=("$t: ok, ${runs:-?} runs, ${cov:-cov ?}, corpus $(ls "$work" | wc -l) files")
  else
    echo "CRASH in $t:"; grep -E "ERROR|SUMMARY|Test unit written|==[0-9]+==" "$B/$t.fuzz.log" | head -20
    summary+=("$t: CRASH (artifacts in $art, log $B/$t.fuzz.log)"); status=1
  fi
done
echo "---- fuzz summary (${SECS}s per target, $JOBS at a time)"
printf '%s\n' "${summary[@]}"
exit $status
