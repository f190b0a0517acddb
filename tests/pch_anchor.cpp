// The one source of exo_test_pch and exo_bench_pch (tests/CMakeLists.txt): object libraries that
// exist only to build the precompiled headers every GCC test or benchmark executable reuses.
