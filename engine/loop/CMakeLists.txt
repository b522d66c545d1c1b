eta_library(eta_loop SOURCES exploration_loop.cpp step_recorder.cpp
            DEPS eta_assess eta_explore eta_gnet eta_perception eta_session
                 nlohmann_json::nlohmann_json)
# One object's whole ETA pipeline (knowledge, exploration, adaptation) over Robot&; every host
# (the continual runner, the GUI worker, eta explore) drives it.
eta_library(eta_episode SOURCES episode.cpp DEPS eta_loop eta_adapt eta_knowledge)
