eta_test(eta_render_tests SOURCES render_test.cpp user_mesh_render_test.cpp DEPS eta_world eta_test_support)
target_compile_definitions(eta_render_tests PRIVATE
  ETA_GOLDEN_DIR="${CMAKE_CURRENT_SOURCE_DIR}/goldens")
