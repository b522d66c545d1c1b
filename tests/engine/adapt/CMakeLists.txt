eta_test(eta_adapt_tests SOURCES adaptation_test.cpp embodied_labels_test.cpp network_memory_test.cpp
         DEPS eta_adapt)
