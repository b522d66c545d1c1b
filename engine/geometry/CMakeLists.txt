eta_library(eta_geometry SOURCES camera.cpp DEPS Eigen3::Eigen)
