eta_test(eta_eval_tests SOURCES rectangle_metric_test.cpp DEPS eta_eval)
