# Mirrors the source tree.
eta_add_components(engine sim app ui)
