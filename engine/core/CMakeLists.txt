eta_library(eta_core SOURCES error.cpp files.cpp)
