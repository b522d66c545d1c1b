#Embodied constraints, quality score and the per - view decision.No torch, no GL.
eta_library(eta_assess SOURCES settings.cpp reachability.cpp assessor.cpp DEPS eta_core eta_grasp
                eta_kinematics eta_perception nlohmann_json::nlohmann_json)
