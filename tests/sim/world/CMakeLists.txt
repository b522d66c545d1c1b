eta_test(eta_world_tests SOURCES physics_world_test.cpp convex_decomposition_test.cpp
         DEPS eta_world eta_assets)
