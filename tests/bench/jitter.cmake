# Executive benchmarks (core/).
#   exo_bench_jitter --seconds N : our 1 kHz wake-up latency vs cyclictest, interleaved slices,
#                                  last stdout line = JSON (see docs/executive.md)
#   exo_bench_executive          : Google Benchmark of the per-tick overheads (virtual clock)
if(EXO_BUILD_BENCH)
  add_executable(exo_bench_jitter ${CMAKE_CURRENT_LIST_DIR}/jitter_bench.cpp)
  target_link_libraries(exo_bench_jitter PRIVATE exo_core CLI11::CLI11 exo_options)
  # Its interface (issue #2): the last line is the agreed JSON, every set gets the same samples.
  # Figures are not gated. Without cyclictest the script exits 77 and ctest reports a skip.
  add_test(NAME JitterBench.LastLineIsTheAgreedJson
           COMMAND sh ${CMAKE_CURRENT_LIST_DIR}/check_jitter_json.sh $<TARGET_FILE:exo_bench_jitter>)
  add_test(NAME JitterBench.NullArmAddsASecondCyclictestSet
           COMMAND sh ${CMAKE_CURRENT_LIST_DIR}/check_jitter_json.sh $<TARGET_FILE:exo_bench_jitter>
                   --null)
  # --fresh: ours in a re-exec'd child per slice; its histogram must come back whole.
  add_test(NAME JitterBench.FreshRunsOursInAChildProcess
           COMMAND sh ${CMAKE_CURRENT_LIST_DIR}/check_jitter_json.sh $<TARGET_FILE:exo_bench_jitter>
                   --fresh)
  set_tests_properties(JitterBench.LastLineIsTheAgreedJson JitterBench.NullArmAddsASecondCyclictestSet
                       JitterBench.FreshRunsOursInAChildProcess
                       PROPERTIES LABELS timing SKIP_RETURN_CODE 77 TIMEOUT 60 RUN_SERIAL TRUE)
  exo_add_bench(exo_bench_executive SOURCES ${CMAKE_CURRENT_LIST_DIR}/executive_bench.cpp
                LIBS exo_core benchmark::benchmark_main)
endif()

# The bench's slice bootstrap (slice_bootstrap.hpp) against known answers: exact ratios,
# coverage of the interval when both sides are alike, power against a truly slower side. Built
# with the bench it serves (host only; under qemu it only cost the cross steps ~10 s).
if(EXO_BUILD_TESTS AND EXO_BUILD_BENCH)
  exo_add_test(exo_bench_tests SOURCES ${CMAKE_CURRENT_LIST_DIR}/slice_bootstrap_test.cpp
               LIBS exo_core)
endif()
