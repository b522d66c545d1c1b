# A small sweep through a real single-node Slurm (slurm_cluster.sh) and through local processes;
# the merged CSV must equal a local run's, byte for byte. Label: slurm.
eta_test(eta_slurm_tests SOURCES sweep_test.cpp DEPS eta_core eta_test_support LABELS slurm)
target_compile_definitions(eta_slurm_tests PRIVATE ETA_BINARY="$<TARGET_FILE:eta>"
  ETA_SLURM_CLUSTER="${CMAKE_CURRENT_SOURCE_DIR}/slurm_cluster.sh")
add_dependencies(eta_slurm_tests eta)
