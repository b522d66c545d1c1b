eta_add_components(gl render assets world robot truth scenario)
