eta_test(eta_ui_tests SOURCES workbench_screenshot_test.cpp worker_knowledge_test.cpp
         worker_backend_test.cpp worker_evaluation_test.cpp DEPS eta_ui eta_test_support)
target_compile_definitions(eta_ui_tests PRIVATE ETA_GOLDEN_DIR="${CMAKE_CURRENT_SOURCE_DIR}/goldens")
