eta_add_components(core geometry grasp dataset gnet eval perception assess kinematics explore
                   knowledge adapt session loop experiment)
