# Benchmarks (Google Benchmark, JSON with --benchmark_format=json). Each area adds a <area>.cmake.
# Module step benchmarks are gathered into one executable, exo_bench_modules.
file(GLOB exo_bench_parts CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(part ${exo_bench_parts})
  include(${part})
endforeach()
get_property(mod_srcs GLOBAL PROPERTY EXO_BENCH_MODULES_SOURCES)
get_property(mod_libs GLOBAL PROPERTY EXO_BENCH_MODULES_LIBS)
if(mod_srcs)
  exo_add_bench(exo_bench_modules SOURCES ${mod_srcs} LIBS ${mod_libs} benchmark::benchmark_main)
endif()
