# exo_strategy: the paper's Fig. 1 as two pure-computation halves — the 1 kHz assist tick
# (AFO -> DMP -> TDE-CFONTSM -> cost) and the once-per-cycle learner (GPR -> encoder ->
# PI²-CMA -> decoder) — joined only by wait-free exchange objects.
file(GLOB EXO_STRATEGY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(exo_strategy STATIC ${EXO_STRATEGY_SOURCES})
target_include_directories(exo_strategy PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(exo_strategy PUBLIC exo_control exo_gait exo_primitives exo_learning exo_core
                                          exo_options)
