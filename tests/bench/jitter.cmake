# Executive benchmarks (core/).
#   exo_bench_jitter --seconds N : our 1 kHz wake-up latency vs cyclictest, interleaved slices,
#                                  last stdout line = JSON (see docs/executive.md)
#   exo_bench_executive          : Google Benchmark of the per-tick overheads (virtual clock)
if(EXO_BUILD_BENCH)
  add_executable(exo_bench_jitter ${CMAKE_CURRENT_LIST_DIR}/jitter_bench.cpp)
  target_link_libraries(exo_bench_jitter PRIVATE exo_core CLI11::CLI11 exo_options)
  exo_add_bench(exo_bench_executive SOURCES ${CMAKE_CURRENT_LIST_DIR}/executive_bench.cpp
                LIBS exo_core benchmark::benchmark_main)
endif()
