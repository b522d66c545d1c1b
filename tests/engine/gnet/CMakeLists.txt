# Torch-free tests (fast to compile) and the libtorch ones (network, reference pipeline, state
# dict crafting) in separate executables.
eta_test(eta_gnet_tests
         SOURCES processing_test.cpp targets_test.cpp trainer_test.cpp training_test.cpp
         DEPS eta_gnet)
eta_test(eta_gnet_torch_tests
         SOURCES state_dict_test.cpp network_test.cpp cornell_reference_test.cpp
         DEPS eta_gnet eta_torch)
