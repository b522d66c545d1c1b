eta_library(eta_gl SOURCES context.cpp DEPS eta_core PkgConfig::EPOXY glfw OpenGL::EGL)
