# The ROS 1 backend's tests, all labelled `ros` (ctest -L ros). The robot tests start a real
# rosmaster on a free loopback port and the test robot node (a Bullet-served stand-in cell).
find_program(ETA_ROSMASTER rosmaster REQUIRED)

function(eta_ros_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} GTest::gtest_main eta_warnings)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 120
    PROPERTIES LABELS ros ENVIRONMENT "ETA_SHARED_DIR=${ETA_SOURCE_ROOT}/../shared")
endfunction()

# No master needed; C++17 because it includes Debian's message headers (see sim/real_robot).
eta_ros_test(eta_ros_unit_tests SOURCES ros_unit_test.cpp DEPS eta_ros)
set_target_properties(eta_ros_unit_tests PROPERTIES CXX_STANDARD 17)
target_compile_definitions(eta_ros_unit_tests PRIVATE ETA_ROS_MSG_DIR="${ETA_ROS_MSG_DIR}")

# The node's ROS side (C++17) and its simulation side (C++20) meet in a ROS-free header.
# A plain library (not eta_library): test code stays out of the `eta` executable.
add_library(eta_ros_test_io STATIC node_io.cpp ros_fixture.cpp)
target_include_directories(eta_ros_test_io PUBLIC ${ETA_SOURCE_ROOT})
target_link_libraries(eta_ros_test_io PUBLIC eta_ros PRIVATE eta_warnings)
set_target_properties(eta_ros_test_io PROPERTIES CXX_STANDARD 17)
target_compile_definitions(eta_ros_test_io PRIVATE ETA_ROSMASTER="${ETA_ROSMASTER}")
add_executable(eta_test_robot_node robot_node.cpp)
target_link_libraries(eta_test_robot_node PRIVATE eta_ros_test_io eta_scenario eta_gl eta_warnings)

eta_ros_test(eta_ros_robot_tests SOURCES ros_robot_test.cpp
             DEPS eta_ros_test_io eta_episode eta_loop eta_session eta_perception eta_gnet eta_sim_robot
                  eta_test_support)
target_compile_definitions(eta_ros_robot_tests PRIVATE
  ETA_TEST_ROBOT_NODE="$<TARGET_FILE:eta_test_robot_node>" ETA_BINARY="$<TARGET_FILE:eta>")
add_dependencies(eta_ros_robot_tests eta_test_robot_node eta)
