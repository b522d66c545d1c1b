# Knowledge infusion (docs/method.md §3): the ResNet encoder, the knowledge pool (exact cosine top-1,
# 0.95 novelty threshold) and OPNet. libtorch only inside encoder.cpp, encoder_training.cpp and
# opnet.cpp; every header is torch-free except encoder_torch.hpp.
eta_library(eta_knowledge
            SOURCES encoder.cpp encoder_training.cpp knowledge_module.cpp knowledge_pool.cpp object_crop.cpp
                    recognition.cpp
                    opnet.cpp
            DEPS eta_core eta_gnet eta_explore eta_opencv Eigen3::Eigen
            PRIVATE_DEPS eta_torch nlohmann_json::nlohmann_json)
