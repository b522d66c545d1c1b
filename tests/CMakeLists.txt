# Mirrors the source tree.
eta_add_components(support engine sim app ui slurm fuzz bad_input)
