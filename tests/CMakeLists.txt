# Mirrors the source tree.
eta_add_components(support engine sim app ui fuzz bad_input)
