# exo_sim: SUNDIALS plant, sim HAL, simulated CANopen drive, fault injection.
# (No exo_modules: the plant needs no algorithm code; keeps sim builds independent of modules.)
file(GLOB_RECURSE EXO_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
if(EXO_SIM_SOURCES)
  add_library(exo_sim STATIC ${EXO_SIM_SOURCES})
  target_include_directories(exo_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(exo_sim PUBLIC exo_hal exo_core exo_options
                                SUNDIALS::cvode SUNDIALS::nvecserial
                                PRIVATE tomlplusplus::tomlplusplus)
else()
  add_library(exo_sim INTERFACE)
endif()
