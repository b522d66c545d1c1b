eta_library(eta_world SOURCES physics_world.cpp scene.cpp scene_renderer.cpp
            convex_decomposition.cpp
            DEPS eta_assets eta_render eta_bullet)
