eta_library(eta_grasp SOURCES grasp.cpp execution.cpp DEPS eta_core eta_geometry)
