eta_library(eta_sim_robot SOURCES sim_robot.cpp DEPS eta_world eta_kinematics)
