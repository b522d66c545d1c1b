eta_test(eta_continual_tests SOURCES continual_runner_test.cpp adaptation_heldout_test.cpp
         DEPS eta_continual eta_sim_experiment eta_test_support)
