# Tests of the `eta` executable itself, run as a user would run it.
eta_test(eta_app_tests SOURCES explore_determinism_test.cpp eval_by_object_test.cpp
         shipped_weights_test.cpp user_meshes_test.cpp damaged_session_test.cpp
         protocol_test.cpp planar_grasp_test.cpp
         DEPS eta_core eta_test_support nlohmann_json::nlohmann_json)
target_compile_definitions(eta_app_tests PRIVATE ETA_BINARY="$<TARGET_FILE:eta>")
add_dependencies(eta_app_tests eta)
