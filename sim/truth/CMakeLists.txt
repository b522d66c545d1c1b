eta_library(eta_truth SOURCES antipodal.cpp dataset_generator.cpp scenario_truth.cpp
            DEPS eta_sim_robot eta_grasp eta_scenario eta_dataset eta_explore eta_loop eta_eval
            PRIVATE_DEPS nlohmann_json::nlohmann_json)
