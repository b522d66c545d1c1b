# GNet: GG-CNN / GG-CNN2, their pre/post-processing, state-dict I/O and training. libtorch is used
# only inside network.cpp, trainer.cpp and state_dict.cpp (zip container); every header is
# torch-free except torch_network.hpp.
eta_library(eta_gnet
            SOURCES state_dict.cpp network.cpp fused_heads.cpp processing.cpp detector.cpp targets.cpp
                    trainer.cpp training.cpp
            DEPS eta_core eta_grasp eta_dataset eta_eval eta_opencv
            PRIVATE_DEPS eta_torch nlohmann_json::nlohmann_json)
