# exo_control: fractional-order operators (Grünwald–Letnikov), signal filters, the TDE-CFONTSM
# low-level controller (paper ref [11]) and the SAC baseline (Kazerooni 2005).
# Pure computation: no I/O, no threads, no clocks; nothing allocates after construction.
file(GLOB EXO_CONTROL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(exo_control STATIC ${EXO_CONTROL_SOURCES})
target_include_directories(exo_control PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(exo_control PUBLIC exo_core exo_options)
# Not a unity build: each source keeps its config specs in an anonymous namespace under short
# names (kDt, kTable, kTorque) that would collide in one TU; six small files, little to gain.
set_target_properties(exo_control PROPERTIES UNITY_BUILD OFF)
