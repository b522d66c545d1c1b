eta_test(eta_adapt_tests SOURCES adaptation_test.cpp DEPS eta_adapt)
