eta_test(eta_truth_tests SOURCES antipodal_test.cpp dataset_generator_test.cpp scenario_truth_test.cpp
         DEPS eta_truth eta_scenario eta_dataset eta_continual)
