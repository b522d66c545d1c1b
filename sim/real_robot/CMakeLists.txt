# The ROS 1 robot: camera, arm and Robotiq gripper over roscpp, behind engine/robot.hpp.
add_library(eta_ros1_deps INTERFACE)
target_include_directories(eta_ros1_deps SYSTEM INTERFACE
  ${roscpp_INCLUDE_DIRS} ${std_msgs_INCLUDE_DIRS} ${sensor_msgs_INCLUDE_DIRS} ${geometry_msgs_INCLUDE_DIRS})
target_link_libraries(eta_ros1_deps INTERFACE
  ${roscpp_LIBRARIES} ${std_msgs_LIBRARIES} ${sensor_msgs_LIBRARIES} ${geometry_msgs_LIBRARIES})
eta_library(eta_ros SOURCES msg_md5.cpp ros_config.cpp motion_gate.cpp interlock.cpp ros_node.cpp
            ros_camera.cpp ros_arm.cpp ros_gripper.cpp ros_robot.cpp
            DEPS eta_core eta_geometry eta_kinematics eta_opencv eta_ros1_deps Threads::Threads nlohmann_json::nlohmann_json)
# Lets app/robot_backend.cpp offer --robot ros only when this library exists.
target_compile_definitions(eta_ros PUBLIC ETA_HAVE_ROS=1)
# The .msg files, for the md5 test.
set(ETA_ROS_MSG_DIR ${CMAKE_CURRENT_SOURCE_DIR}/msg CACHE INTERNAL "")
# Debian's generated ROS 1 message headers use std::allocator<void>::rebind, removed in C++20:
# every translation unit that includes them is C++17. The public headers of this library include
# no ROS headers, so C++20 code (the app, the loop, the tests) uses them freely.
set_target_properties(eta_ros PROPERTIES CXX_STANDARD 17)
