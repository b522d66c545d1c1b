# On-disk sessions: manifest, steps, annotations, Cornell export. OpenCV + JSON, no torch.
eta_library(eta_session SOURCES format.cpp writer.cpp reader.cpp cornell_export.cpp
            DEPS eta_core eta_grasp eta_dataset eta_opencv nlohmann_json::nlohmann_json)
target_compile_definitions(eta_session PRIVATE ETA_TOOL_VERSION="eta ${PROJECT_VERSION}")
