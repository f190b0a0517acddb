// Invariant check for the hal fuzzers: a violated property is a crash libFuzzer records.
#pragma once

#include <cstdio>
#include <cstdlib>

#define EXO_FUZZ_CHECK(cond)                                                              \
  do {                                                                                    \
    if (!(cond)) {                                                                        \
      std::fprintf(stderr, "%s:%d: invariant violated: %s\n", __FILE__, __LINE__, #cond); \
      std::abort();                                                                       \
    }                                                                                     \
  } while (0)
