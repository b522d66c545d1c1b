# robotiq_2f_gripper_control/Robotiq2FGripper_robot_output: the command registers of a Robotiq
# 2F-85/140 (ros-industrial/robotiq). Carried here so the workbench speaks the driver's protocol
# without its package; md5 481503a99d995d0e403b7ee708c6862c (checked by tests/sim/real_robot).
uint8 rACT  # 1 = activate (0 resets the gripper)
uint8 rGTO  # 1 = go to the requested position
uint8 rATR  # 1 = automatic release (emergency)
uint8 rPR   # requested position: 0 = open, 255 = closed
uint8 rSP   # speed: 0 = slowest, 255 = fastest
uint8 rFR   # force: 0 = lowest, 255 = highest
