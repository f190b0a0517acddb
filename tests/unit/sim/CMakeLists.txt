# Sim plant, sensors, faults and SimHal tests.
if(NOT EXO_BUILD_SIM)
  return()
endif()
file(GLOB sim_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
exo_add_test(exo_sim_tests SOURCES ${sim_test_sources} LIBS exo_sim exo_alloc_guard)
target_include_directories(exo_sim_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
