eta_test(eta_assets_tests
  SOURCES primitives_test.cpp mesh_io_test.cpp catalogue_test.cpp procedural_objects_test.cpp
          user_meshes_test.cpp
  DEPS eta_assets eta_opencv nlohmann_json::nlohmann_json)
