# Mirrors the source tree.
eta_add_components(support engine sim app ui slurm fuzz bad_input)
# The ROS 1 backend's tests exist when the backend does (ETA_WITH_ROS, see sim/CMakeLists.txt).
if(ETA_WITH_ROS)
  eta_add_components(ros)
endif()
