# The paper's strategy on the SPEX HAL: `exo run --bus virtual` (CiA 402 drives over the scenario's
# CVODE plant, lock-step) against `exo sim` of the same scenario.
if(TARGET exo AND EXO_BUILD_SIM AND NOT CMAKE_CROSSCOMPILING)
  exo_add_test(exo_spex_strategy_tests SOURCES ${CMAKE_CURRENT_LIST_DIR}/spex_strategy_test.cpp
               LIBS exo_core LABELS integration)
  target_compile_definitions(exo_spex_strategy_tests PRIVATE EXO_BIN="$<TARGET_FILE:exo>")
  add_dependencies(exo_spex_strategy_tests exo)
endif()
