# The method. Depends on Eigen, OpenCV, nlohmann-json and (only inside gnet/, knowledge/, adapt/)
# libtorch. Never GL, ImGui or Bullet.
eta_add_components(core geometry grasp dataset gnet eval perception assess kinematics explore
                   knowledge adapt session loop experiment)
