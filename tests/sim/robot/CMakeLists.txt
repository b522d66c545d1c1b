eta_test(eta_sim_robot_tests SOURCES sim_robot_test.cpp DEPS eta_sim_robot eta_assets)
