eta_library(eta_test_support SOURCES golden.cpp DEPS eta_core eta_opencv)
