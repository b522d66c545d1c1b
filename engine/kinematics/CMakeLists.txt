eta_library(eta_kinematics SOURCES arm.cpp DEPS eta_core Eigen3::Eigen)
