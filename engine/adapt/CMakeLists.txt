# Test-time adaptation of GNet (docs/method.md §7): pseudo-labels from the loop's records, Smooth L1
# fine-tuning through GnetTrainer, rollback guard. Torch-free (libtorch stays inside eta_gnet).
eta_library(eta_adapt SOURCES adaptation.cpp embodied_labels.cpp network_memory.cpp
            DEPS eta_gnet eta_loop PRIVATE_DEPS nlohmann_json::nlohmann_json)
