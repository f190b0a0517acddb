# exo_core: executive, clocks, RT setup, wait-free exchange, telemetry, safety, config.
# Depends only on the C++ standard library, Eigen and toml++ (config loading at start-up).
file(GLOB EXO_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(exo_core STATIC ${EXO_CORE_SOURCES})
target_include_directories(exo_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(exo_core PUBLIC Eigen3::Eigen Threads::Threads exo_options
                               PRIVATE tomlplusplus::tomlplusplus)
