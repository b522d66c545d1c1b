eta_library(eta_scenario SOURCES scenario.cpp DEPS eta_sim_robot eta_assets)
