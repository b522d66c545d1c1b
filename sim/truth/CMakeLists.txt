eta_library(eta_truth SOURCES antipodal.cpp DEPS eta_sim_robot eta_grasp)
