# libFuzzer targets (clang only). Each area adds tests/fuzz/<area>.cmake (included by glob) and
# declares its fuzzers with exo_add_fuzzer(). Names must start with `fuzz_`; ci/fuzz.sh finds
# and runs every such target, with the seed corpus tests/fuzz/corpus/<name without fuzz_>/ (or
# the longest existing prefix of it split at '_', e.g. fuzz_config_loaders -> corpus/config/).
#
# Build: ci/fuzz.sh (clang++, -fsanitize=fuzzer,address,undefined; the libraries under test
# get -fsanitize=fuzzer-no-link + ASan/UBSan through EXO_SANITIZE / CMAKE_CXX_FLAGS).
option(EXO_BUILD_FUZZ "Build the libFuzzer targets in tests/fuzz (requires clang)" OFF)
if(NOT EXO_BUILD_FUZZ)
  return()
endif()
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "EXO_BUILD_FUZZ=ON needs CMAKE_CXX_COMPILER=clang++ (libFuzzer)")
endif()

set(EXO_FUZZ_SANITIZE "fuzzer,address,undefined" CACHE STRING "-fsanitize= list for fuzzers")
add_custom_target(exo_fuzzers)

# exo_add_fuzzer(<fuzz_name> SOURCES ... LIBS ...)
function(exo_add_fuzzer name)
  cmake_parse_arguments(F "" "" "SOURCES;LIBS" ${ARGN})
  if(NOT name MATCHES "^fuzz_")
    message(FATAL_ERROR "fuzz target '${name}' must be named fuzz_*")
  endif()
  add_executable(${name} ${F_SOURCES})
  target_link_libraries(${name} PRIVATE ${F_LIBS} exo_options)
  target_compile_options(${name} PRIVATE -fsanitize=${EXO_FUZZ_SANITIZE} -fno-omit-frame-pointer)
  target_link_options(${name} PRIVATE -fsanitize=${EXO_FUZZ_SANITIZE})
  target_compile_definitions(${name} PRIVATE EXO_SOURCE_DIR="${EXO_SOURCE_DIR}"
                                             EXO_CONFIG_DIR="${EXO_CONFIG_DIR}")
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz-bin)
  add_dependencies(exo_fuzzers ${name})
endfunction()

file(GLOB exo_fuzz_parts CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(part ${exo_fuzz_parts})
  include(${part})
endforeach()
