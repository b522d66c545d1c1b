eta_library(eta_grasp SOURCES grasp.cpp DEPS eta_geometry)
