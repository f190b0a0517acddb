# modules/control step benchmarks, gathered into exo_bench_modules by tests/bench/CMakeLists.txt.
set_property(GLOBAL APPEND PROPERTY EXO_BENCH_MODULES_SOURCES
             ${CMAKE_CURRENT_LIST_DIR}/bench_modules_control.cpp)
set_property(GLOBAL APPEND PROPERTY EXO_BENCH_MODULES_LIBS exo_control)
