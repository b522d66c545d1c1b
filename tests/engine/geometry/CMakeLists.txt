eta_test(eta_geometry_tests SOURCES camera_test.cpp DEPS eta_geometry)
