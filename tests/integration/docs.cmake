# Docs area: docs/parameters.md must be exactly what `exo params` prints from the schemas that
# validate the config files, so the table in docs/ can never drift from the code.
# Regenerate with: ci/gen-docs.sh
if(TARGET exo AND EXO_BUILD_SIM)
  add_test(NAME Docs.ParameterTableMatchesTheSchemas
    COMMAND ${CMAKE_COMMAND} -DEXO=$<TARGET_FILE:exo>
            -DDOC=${PROJECT_SOURCE_DIR}/docs/parameters.md
            -P ${CMAKE_CURRENT_LIST_DIR}/docs/check_parameters_md.cmake)
  set_tests_properties(Docs.ParameterTableMatchesTheSchemas PROPERTIES LABELS "integration;docs")
endif()
