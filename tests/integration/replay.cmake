# Replay area: `exo sim --record` + `exo replay` reproduce the commands bit for bit; the UDP live
# view (`exo sim --udp`) sends PlotJuggler-style JSON datagrams at the requested rate.
if(TARGET exo AND EXO_BUILD_SIM AND NOT CMAKE_CROSSCOMPILING)
  exo_add_test(exo_replay_integration_tests SOURCES ${CMAKE_CURRENT_LIST_DIR}/replay_test.cpp
               LIBS exo_firmware exo_alloc_guard LABELS integration)
  target_compile_definitions(exo_replay_integration_tests PRIVATE EXO_BIN="$<TARGET_FILE:exo>")
  add_dependencies(exo_replay_integration_tests exo)
endif()
