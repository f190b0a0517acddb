# Integration tests: each area adds a <area>.cmake with its own exo_add_test calls.
file(GLOB exo_integration_parts CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(part ${exo_integration_parts})
  include(${part})
endforeach()
