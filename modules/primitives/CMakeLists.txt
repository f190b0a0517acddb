# exo_primitives: rhythmic DMP (Ijspeert 2013), phase-locked to the AFO. Pure computation.
add_library(exo_primitives STATIC src/rhythmic_dmp.cpp src/dmp_params.cpp)
target_include_directories(exo_primitives PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(exo_primitives PUBLIC exo_core exo_options)
