eta_library(eta_eval SOURCES rectangle_metric.cpp DEPS eta_grasp Eigen3::Eigen)
