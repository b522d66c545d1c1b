eta_test(eta_assess_tests SOURCES settings_test.cpp criteria_test.cpp assessor_test.cpp
         DEPS eta_assess eta_explore)
# Timing of segmentation + hull + scoring at 640x480 (prints figures; not a test).
add_executable(eta_assess_bench assess_bench.cpp)
target_link_libraries(eta_assess_bench PRIVATE eta_assess eta_warnings)
