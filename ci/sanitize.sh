#!/usr/bin/env bash
# Sanitizer runs of the unit tests (core, safety, control, gait, primitives, learning, hal, sim,
# strategy) and
# of the strategy integration test (RT tick + learner thread through the executive):
#   asan preset: ASan + UBSan (build/asan), every listed executable;
#   tsan preset: ThreadSanitizer (build/tsan), the executables with threads only (see SKIP_TSAN).
# Builds only those targets, -j${JOBS:-2}; prints one line per executable and a summary; exits
# non-zero on any failure or sanitizer report. Usage: ci/sanitize.sh [asan|tsan|all]
set -uo pipefail
cd "$(dirname "$0")/.."
which="${1:-all}"
jobs="${JOBS:-2}"
unit=(exo_core_tests exo_safety_tests exo_control_tests exo_gait_tests exo_primitives_tests
      exo_learning_tests exo_hal_tests exo_sim_tests exo_strategy_tests)
integ=(exo_strategy_integration_tests)
# Pure single-threaded computation: TSan can only report races between threads, and these
# executables start none (control, gait, primitives, learning, sim, strategy units). They run
# under ASan+UBSan.
SKIP_TSAN=(exo_control_tests exo_gait_tests exo_primitives_tests exo_learning_tests exo_sim_tests
           exo_strategy_tests)
# Timing tests measure wall-clock jitter: meaningless 2-20x slower under a sanitizer.
# The two end-to-end training tests (TrainPipeline.*, Autoencoder.LearnsA2dManifold*) take 70 s of
# the learning suite's 128 s under ASan; the same code (MLP forward/backward, Adam, GPR fit,
# the model file) runs under ASan in the shorter tests (finite-difference gradients, determinism,
# sklearn agreement, model round trip), so CI leaves them to the dev build.
filter_out='-*Timing*:*Jitter*:*WallClock*:*RealTime*:TrainPipeline.*:Autoencoder.LearnsA2dManifold*'
# Per preset:executable, run only these tests. Under TSan the three full paper scenarios take
# minutes (each is a whole learning run); the RT/learner exchange they share with the plant is
# what StrategyRtPath.* exercises (executive + RT tick + learner thread + SPSC channels, 100 000+
# ticks with cycle boundaries and policy switches), so TSan runs those.
declare -A ONLY=( [tsan:exo_strategy_integration_tests]="StrategyRtPath.*" )
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=0:halt_on_error=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
export TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1"
fail=0
summary=()
start=$(date +%s)

run_preset() {
  local preset="$1"; shift
  local targets=("$@")
  local dir="build/$preset"
  mkdir -p build
  echo "=== $preset: configure + build ${targets[*]} (-j$jobs)"
  # Warnings are the dev build's job (-Werror there); at -O0 GCC reports a few more that would
  # stop a sanitizer run before it finds anything at run time.
  cmake --preset "$preset" -DEXO_BUILD_BENCH=OFF -DEXO_WERROR=OFF >"$dir.configure.log" 2>&1 \
    || { echo "configure failed: $dir.configure.log"; fail=1; return; }
  local t0=$(date +%s)
  if ! cmake --build "$dir" --target "${targets[@]}" -j "$jobs" >"$dir.build.log" 2>&1; then
    echo "build failed ($dir.build.log):"; grep -m20 -E "error|FAILED" "$dir.build.log"
    fail=1; return
  fi
  echo "    built in $(( $(date +%s) - t0 )) s"
  # Run $jobs processes at a time (the sanitizers slow the tests 2-10x). Every executable is split
  # into $jobs gtest shards, so a long one (the strategy integration test, 65 s under ASan) does
  # not run alone at the end; the callers list the long ones first.
  local -a specs=()
  for t in "${targets[@]}"; do
    local exe
    exe=$(find "$dir/tests" -type f -name "$t" -perm -u+x | head -1)
    if [[ -z "$exe" ]]; then summary+=("$preset $t: NOT FOUND"); fail=1; continue; fi
    for ((k = 0; k < jobs; ++k)); do specs+=("$t $exe $k $jobs"); done
  done
  for spec in "${specs[@]}"; do
    while (( $(jobs -rp | wc -l) >= jobs )); do wait -n; done
    run_one "$preset" $spec &
  done
  wait
  for spec in "${specs[@]}"; do
    read -r t exe k shards <<<"$spec"
    local log="$dir/$t.$k.log" what="$t"
    (( shards > 1 )) && what="$t (shard $((k + 1))/$shards)"
    local rc; rc=$(cat "$log.rc" 2>/dev/null || echo 1)
    if [[ "$rc" == 0 ]]; then
      local n; n=$(grep -oE '\[  PASSED  \] [0-9]+' "$log" | grep -oE '[0-9]+' || echo 0)
      summary+=("$preset $what: ok ($n tests, $(cat "$log.s") s)")
    else
      fail=1
      summary+=("$preset $what: FAILED ($(cat "$log.s" 2>/dev/null) s, see $log)")
      grep -m5 -E "ERROR: (Address|Thread|Leak)Sanitizer|runtime error|WARNING: ThreadSanitizer|\[  FAILED  \]" "$log"
    fi
  done
}

# run_one <preset> <test> <exe> <shard> <shards>: one executable (or one gtest shard of it);
# writes build/<preset>/<test>.<shard>.log, .rc (exit status) and .s (seconds).
run_one() {
  local preset="$1" t="$2" exe="$3" k="$4" shards="$5"
  local log="build/$preset/$t.$k.log" t1 rc=0
  rm -f "$log.rc"  # a result left by an earlier run must not stand in for this one
  t1=$(date +%s)
  local filter="$filter_out"
  [[ -n "${ONLY[$preset:$t]:-}" ]] && filter="${ONLY[$preset:$t]}$filter_out"
  EXO_CONFIG_DIR="$PWD/config" GTEST_TOTAL_SHARDS="$shards" GTEST_SHARD_INDEX="$k" \
    "$exe" --gtest_filter="$filter" >"$log" 2>&1 || rc=$?
  echo "$rc" >"$log.rc"
  echo $(( $(date +%s) - t1 )) >"$log.s"
}

if [[ "$which" == asan || "$which" == all ]]; then
  run_preset asan "${integ[@]}" "${unit[@]}"
fi
if [[ "$which" == tsan || "$which" == all ]]; then
  tsan_targets=()
  for t in "${integ[@]}" "${unit[@]}"; do
    skip=0; for s in "${SKIP_TSAN[@]}"; do [[ "$t" == "$s" ]] && skip=1; done
    if (( skip )); then summary+=("tsan $t: skipped (single-threaded computation)"); else tsan_targets+=("$t"); fi
  done
  run_preset tsan "${tsan_targets[@]}"
fi
echo
echo "=== sanitizers: $(( $(date +%s) - start )) s"
printf '  %s\n' "${summary[@]}"
passed=0; failed=0
for s in "${summary[@]}"; do
  case "$s" in *": ok"*) passed=$((passed+1));; *FAILED*|*"NOT FOUND"*) failed=$((failed+1));; esac
done
echo "$passed passed, $failed failed"
exit $fail
