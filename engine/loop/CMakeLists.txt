eta_library(eta_loop SOURCES exploration_loop.cpp
            DEPS eta_assess eta_explore eta_gnet eta_perception nlohmann_json::nlohmann_json)
