# exo_bench_sim: real-time factor of SimHal with a trivial PD controller in the loop, checked
# against the fixed-step RK4 reference in the same run. Last stdout line: one JSON object.
if(EXO_BUILD_SIM)
  exo_add_bench(exo_bench_sim SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/sim_bench.cpp LIBS exo_sim)
  if(TARGET exo_bench_sim)
    target_include_directories(exo_bench_sim PRIVATE ${EXO_SOURCE_DIR}/tests/unit/sim)
  endif()
endif()
