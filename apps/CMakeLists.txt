# exo_firmware: assembles HAL + strategy + executive into the firmware's two tasks (used by the
# `exo` subcommands and by the integration tests). apps/exo is the thin executable.
file(GLOB EXO_FW_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/firmware/src/*.cpp)
if(NOT EXO_BUILD_SIM)
  list(FILTER EXO_FW_SOURCES EXCLUDE REGEX "(sim_[a-z_]*|fault_campaign|fault_report)\\.cpp$")
endif()
add_library(exo_firmware STATIC ${EXO_FW_SOURCES})
target_include_directories(exo_firmware PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/firmware/include)
target_link_libraries(exo_firmware PUBLIC exo_modules exo_hal exo_core exo_options
                                   PRIVATE tomlplusplus::tomlplusplus)
if(EXO_BUILD_SIM)
  target_link_libraries(exo_firmware PUBLIC exo_sim)
endif()
target_compile_definitions(exo_firmware PRIVATE EXO_SOURCE_DIR="${EXO_SOURCE_DIR}")
add_subdirectory(exo)
