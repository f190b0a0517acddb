# Strategy tests at the exchange between the RT tick and the learner: policy acceptance, the
# reaction to a stalled learner, refused rollouts, and the supervisor's authority over IDLE.
file(GLOB strategy_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
exo_add_test(exo_strategy_tests SOURCES ${strategy_tests} LIBS exo_firmware exo_alloc_guard)
