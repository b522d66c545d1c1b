eta_library(eta_scenario SOURCES scenario.cpp overview.cpp DEPS eta_sim_robot eta_assets eta_explore)
# The continual ETA runner (knowledge + exploration + adaptation over a sequence of objects).
eta_library(eta_continual SOURCES continual_runner.cpp evaluation.cpp first_view.cpp
            DEPS eta_scenario eta_truth eta_episode eta_loop eta_adapt eta_knowledge eta_eval eta_perception
                 eta_assess eta_session PRIVATE_DEPS nlohmann_json::nlohmann_json)
