# robotiq_2f_gripper_control/Robotiq2FGripper_robot_input: the status registers of a Robotiq
# 2F-85/140 (ros-industrial/robotiq); md5 17d49e32c00f4f2fb4fe664060553362 (checked by tests/sim/real_robot).
uint8 gACT  # activation echo
uint8 gGTO  # go-to echo
uint8 gSTA  # 0 = reset, 1 = activating, 3 = activation complete
uint8 gOBJ  # 0 = moving, 1 = stopped opening on an object, 2 = stopped closing on an object, 3 = at the requested position (no object)
uint8 gFLT  # fault code, 0 = none
uint8 gPR   # echo of the requested position
uint8 gPO   # actual position: 0 = open, 255 = closed
uint8 gCU   # motor current, about 10 mA per count
