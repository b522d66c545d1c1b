# The paper's experiments in simulation: how each row (baseline, finetune-gt, ETA single / multi)
# and each ablation unit is measured. engine/experiment holds the units and tables as data.
eta_library(eta_sim_experiment SOURCES methods.cpp
            DEPS eta_continual eta_experiment eta_truth eta_dataset eta_gnet
            PRIVATE_DEPS nlohmann_json::nlohmann_json)
