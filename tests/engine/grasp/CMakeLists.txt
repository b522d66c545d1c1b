eta_test(eta_grasp_tests SOURCES grasp_test.cpp execution_test.cpp DEPS eta_grasp)
