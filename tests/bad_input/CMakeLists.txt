# The bad-input table (docs/bad_inputs.md) and the SIGKILL test of the real `eta explore`.
eta_test(eta_bad_input_tests SOURCES bad_input_test.cpp
         DEPS eta_dataset eta_session eta_assets eta_gnet eta_loop)

# Starts build/eta itself (several runs of a few seconds each): labelled slow, and left out of
# the sanitizer run, where the GL/Mesa and libtorch stack of the child would dominate.
eta_test(eta_explore_kill_tests SOURCES explore_kill_test.cpp DEPS eta_session eta_gnet)
add_dependencies(eta_explore_kill_tests eta)
target_compile_definitions(eta_explore_kill_tests PRIVATE ETA_BINARY="$<TARGET_FILE:eta>")
