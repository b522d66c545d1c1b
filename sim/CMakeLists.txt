# The simulated world: GL contexts, renderer, assets, Bullet physics, simulated robot.
eta_add_components(gl render assets world robot truth scenario)
