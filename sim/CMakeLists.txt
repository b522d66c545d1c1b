# The simulated world: GL contexts, renderer, assets, Bullet physics, simulated robot.
eta_add_components(gl render assets world robot truth scenario experiment)

# sim/ holds the implementations of the engine's world interfaces (engine/robot.hpp: Robot,
# Camera). The Bullet robot above is the first; the ROS 1 robot in sim/real_robot is the second, kept
# here (the top level is fixed to app/ sim/ engine/ ui/ assets/ sessions/ tests/) so the engine
# never depends on either. ETA_WITH_ROS defaults to ON where Debian's ROS 1 packages are
# installed (scripts/setup installs them) and the backend compiles out cleanly without them.
find_package(roscpp QUIET)
find_package(std_msgs QUIET)
find_package(sensor_msgs QUIET)
find_package(geometry_msgs QUIET)
if(roscpp_FOUND AND std_msgs_FOUND AND sensor_msgs_FOUND AND geometry_msgs_FOUND)
  set(eta_ros_default ON)
else()
  set(eta_ros_default OFF)
endif()
option(ETA_WITH_ROS "Build the ROS 1 robot backend (sim/real_robot) and its tests" ${eta_ros_default})
if(ETA_WITH_ROS)
  if(NOT eta_ros_default)
    message(FATAL_ERROR "ETA_WITH_ROS is ON but roscpp / std_msgs / sensor_msgs / geometry_msgs "
                        "were not found: run scripts/setup or configure with -DETA_WITH_ROS=OFF")
  endif()
  eta_add_components(real_robot)
endif()
