# Safety area: the reduced fault-injection campaign (CI, < 60 s) and the one-hour soak. The soak
# is labelled `soak` (not `integration`) so CI can run it in its own step:
#   ctest --preset dev -LE soak     # everything else
#   ctest --preset dev -L soak      # the soak (a few minutes), or ci/soak.sh for 24 h
if(EXO_BUILD_SIM)
  exo_add_test(exo_faults_campaign_tests
    SOURCES ${CMAKE_CURRENT_LIST_DIR}/faults_campaign_test.cpp
    LIBS exo_firmware exo_alloc_guard
    LABELS integration faults)
  if(TARGET exo)
    target_compile_definitions(exo_faults_campaign_tests PRIVATE EXO_BIN="$<TARGET_FILE:exo>")
    add_dependencies(exo_faults_campaign_tests exo)
  endif()
  exo_add_test(exo_soak_tests
    SOURCES ${CMAKE_CURRENT_LIST_DIR}/soak_test.cpp
    LIBS exo_firmware exo_alloc_guard Threads::Threads
    LABELS soak)
endif()
