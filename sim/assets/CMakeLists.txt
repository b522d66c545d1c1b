# Object assets: triangle meshes, procedural primitives and objects, mesh I/O (assimp), catalogue.
eta_library(eta_assets
  SOURCES mesh.cpp primitives.cpp mesh_io.cpp catalogue.cpp procedural_shapes.cpp
          procedural_objects.cpp
  DEPS eta_core Eigen3::Eigen
  PRIVATE_DEPS assimp::assimp nlohmann_json::nlohmann_json eta_dataset eta_opencv)
