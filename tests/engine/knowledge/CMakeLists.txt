eta_test(eta_knowledge_tests SOURCES knowledge_pool_test.cpp opnet_test.cpp encoder_test.cpp
                                        object_crop_test.cpp
         DEPS eta_knowledge)
