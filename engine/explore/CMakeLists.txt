eta_library(eta_explore SOURCES viewpoints.cpp start_strategy.cpp view_profile.cpp DEPS eta_core eta_geometry
                eta_kinematics nlohmann_json::nlohmann_json)
