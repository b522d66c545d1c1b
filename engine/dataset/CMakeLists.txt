eta_library(eta_dataset SOURCES images.cpp rectangles.cpp dataset.cpp
            DEPS eta_core eta_grasp eta_opencv)
