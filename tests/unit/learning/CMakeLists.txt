file(GLOB learning_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
exo_add_test(exo_learning_tests SOURCES ${learning_tests} LIBS exo_learning exo_alloc_guard)
target_compile_definitions(exo_learning_tests PRIVATE
  EXO_LEARNING_TEST_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
  EXO_SYSTEM_PYTHON="/usr/bin/python3")
