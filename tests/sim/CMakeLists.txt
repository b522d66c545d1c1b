eta_add_components(gl render assets world robot truth scenario)
# The ROS 1 backend's tests exist when the backend does (ETA_WITH_ROS, see sim/CMakeLists.txt).
if(ETA_WITH_ROS)
  eta_add_components(real_robot)
endif()
