# Safety supervisor tests: transitions, limits, ramp, config, allocation.
file(GLOB safety_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
exo_add_test(exo_safety_tests SOURCES ${safety_tests} LIBS exo_core exo_alloc_guard)
