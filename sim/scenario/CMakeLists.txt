eta_library(eta_scenario SOURCES scenario.cpp overview.cpp DEPS eta_sim_robot eta_assets eta_explore)
