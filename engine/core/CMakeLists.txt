eta_library(eta_core SOURCES error.cpp files.cpp limits.cpp paths.cpp progress.cpp strings.cpp)
# Only paths.cpp sees the source directory, so other objects stay identical across checkouts.
set_source_files_properties(paths.cpp PROPERTIES
  COMPILE_DEFINITIONS ETA_SOURCE_DIR="${ETA_SOURCE_ROOT}")
