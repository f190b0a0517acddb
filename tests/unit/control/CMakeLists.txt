exo_add_test(exo_control_tests
  SOURCES gl_fractional_test.cpp low_pass_test.cpp tde_cfontsm_closed_loop_test.cpp
          tde_cfontsm_params_test.cpp tde_cfontsm_rt_test.cpp sensitivity_amplification_test.cpp
  LIBS exo_control exo_alloc_guard)
