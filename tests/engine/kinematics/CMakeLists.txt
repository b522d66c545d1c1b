eta_test(eta_kinematics_tests SOURCES arm_test.cpp DEPS eta_kinematics)
