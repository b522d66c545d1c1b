eta_library(eta_assets SOURCES mesh.cpp DEPS eta_core Eigen3::Eigen)
