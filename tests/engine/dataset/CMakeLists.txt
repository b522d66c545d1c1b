eta_test(eta_dataset_tests SOURCES dataset_test.cpp DEPS eta_dataset)
