eta_test(eta_explore_tests SOURCES viewpoints_test.cpp start_strategy_test.cpp view_profile_test.cpp
         DEPS eta_explore)
