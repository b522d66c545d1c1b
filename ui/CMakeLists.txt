# ImGui panels, one per file.
eta_add_components(panels)
