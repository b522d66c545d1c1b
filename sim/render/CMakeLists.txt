eta_library(eta_render SOURCES renderer.cpp depth_noise.cpp visualize.cpp DEPS eta_gl eta_assets eta_geometry eta_grasp eta_assess eta_opencv)
