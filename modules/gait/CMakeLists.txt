# exo_gait: adaptive-oscillator pool (gait frequency, amplitude, phase). Pure computation.
add_library(exo_gait STATIC src/afo_pool.cpp src/afo_params.cpp src/phase_anchor.cpp
                            src/amplitude_tracker.cpp)
target_include_directories(exo_gait PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(exo_gait PUBLIC exo_core exo_options)
# Not a unity build: both oscillator sources define their own kTwoPi; four small files.
set_target_properties(exo_gait PROPERTIES UNITY_BUILD OFF)
