# hal unit tests. The simulated CiA 402 drive (sim/src/canopen_drive*.cpp) is compiled in
# directly: it needs only exo_hal, and the protocol tests must not depend on the SUNDIALS plant.
set(hal_simdrive ${EXO_SOURCE_DIR}/sim/src/canopen_drive.cpp
                 ${EXO_SOURCE_DIR}/sim/src/canopen_drive_mechanics.cpp)
file(GLOB hal_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
exo_add_test(exo_hal_tests SOURCES ${hal_tests} ${hal_simdrive} LIBS exo_hal exo_alloc_guard)
target_include_directories(exo_hal_tests PRIVATE ${EXO_SOURCE_DIR}/sim/include
                                                 ${CMAKE_CURRENT_SOURCE_DIR})
