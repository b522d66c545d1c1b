eta_library(eta_loop SOURCES exploration_loop.cpp session_step.cpp
            DEPS eta_assess eta_explore eta_gnet eta_perception eta_session
                 nlohmann_json::nlohmann_json)
