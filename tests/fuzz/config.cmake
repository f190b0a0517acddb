# Config loader fuzzers.
#  fuzz_config          Document::parse + a generic walk of every Section getter + load_safety.
#  fuzz_config_loaders  the same input through every loader registered with `exo params`
#                       (apps/exo/params_*.cpp), so each module's loader is fuzzed as it lands.
exo_add_fuzzer(fuzz_config SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_config.cpp LIBS exo_core)

file(GLOB exo_fuzz_param_sources CONFIGURE_DEPENDS ${EXO_SOURCE_DIR}/apps/exo/params_*.cpp)
exo_add_fuzzer(fuzz_config_loaders
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_config_loaders.cpp ${exo_fuzz_param_sources}
  LIBS exo_modules exo_hal exo_core)
target_include_directories(fuzz_config_loaders PRIVATE ${EXO_SOURCE_DIR}/apps/exo)
if(TARGET exo_sim)
  target_link_libraries(fuzz_config_loaders PRIVATE exo_sim)
endif()
