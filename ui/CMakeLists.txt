# The workbench GUI: a worker thread owns the simulation and its EGL context; the UI thread draws
# ImGui panels (one per file under panels/) from published snapshots and queues commands.
file(GLOB ETA_UI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/panels/*.cpp)
eta_library(eta_ui SOURCES ${ETA_UI_SOURCES}
            DEPS eta_scenario eta_continual eta_sim_experiment eta_truth eta_episode eta_loop eta_session eta_eval eta_gl PkgConfig::IMGUI ${CMAKE_DL_LIBS} Threads::Threads)
