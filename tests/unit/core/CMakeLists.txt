file(GLOB core_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
exo_add_test(exo_core_tests SOURCES ${core_tests} LIBS exo_core exo_alloc_guard)
