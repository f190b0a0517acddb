exo_add_test(exo_gait_tests SOURCES gait_file_test.cpp afo_pool_test.cpp phase_anchor_test.cpp
             amplitude_tracker_test.cpp
             LIBS exo_gait exo_alloc_guard)
