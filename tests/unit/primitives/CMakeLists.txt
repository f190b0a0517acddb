exo_add_test(exo_primitives_tests SOURCES rhythmic_dmp_test.cpp
             LIBS exo_primitives exo_alloc_guard)
