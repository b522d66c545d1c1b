#pragma once
// The Robotiq 2F register messages of ros-industrial's robotiq_2f_gripper_control package, written
// by hand (the package is not in Debian): plain structs with the ros::message_traits and the
// Serializer gencpp would have generated. Their definitions are the .msg files next to this header
// (sim/real_robot/msg), and their md5 sums are the standard ones, so they interoperate with the
// real driver (Robotiq2FGripperRtuNode / TcpNode); tests/sim/real_robot recomputes the sums from
// the .msg text.
#include <ros/message_traits.h>
#include <ros/serialization.h>

#include <boost/shared_ptr.hpp>
#include <cstdint>

namespace robotiq_2f_gripper_control {

struct Robotiq2FGripper_robot_output {
  uint8_t rACT = 0;  // 1 = activate (0 resets)
  uint8_t rGTO = 0;  // 1 = go to the requested position
  uint8_t rATR = 0;  // 1 = automatic release
  uint8_t rPR = 0;   // requested position: 0 = open, 255 = closed
  uint8_t rSP = 0;   // speed
  uint8_t rFR = 0;   // force
  using Ptr = boost::shared_ptr<Robotiq2FGripper_robot_output>;
  using ConstPtr = boost::shared_ptr<const Robotiq2FGripper_robot_output>;
};

struct Robotiq2FGripper_robot_input {
  uint8_t gACT = 0;
  uint8_t gGTO = 0;
  uint8_t gSTA = 0;  // 3 = activation complete
  uint8_t gOBJ = 0;  // 0 moving, 1 object while opening, 2 object while closing, 3 at position
  uint8_t gFLT = 0;
  uint8_t gPR = 0;  // echo of the requested position
  uint8_t gPO = 0;  // actual position
  uint8_t gCU = 0;
  using Ptr = boost::shared_ptr<Robotiq2FGripper_robot_input>;
  using ConstPtr = boost::shared_ptr<const Robotiq2FGripper_robot_input>;
};

// The .msg texts exactly as in sim/real_robot/msg (the test compares them byte for byte).
inline constexpr const char* kRobotOutputDefinition =
    "# robotiq_2f_gripper_control/Robotiq2FGripper_robot_output: the command registers of a "
    "Robotiq\n"
    "# 2F-85/140 (ros-industrial/robotiq). Carried here so the workbench speaks the driver's "
    "protocol\n"
    "# without its package; md5 481503a99d995d0e403b7ee708c6862c (checked by "
    "tests/sim/real_robot).\n"
    "uint8 rACT  # 1 = activate (0 resets the gripper)\n"
    "uint8 rGTO  # 1 = go to the requested position\n"
    "uint8 rATR  # 1 = automatic release (emergency)\n"
    "uint8 rPR   # requested position: 0 = open, 255 = closed\n"
    "uint8 rSP   # speed: 0 = slowest, 255 = fastest\n"
    "uint8 rFR   # force: 0 = lowest, 255 = highest\n";
inline constexpr const char* kRobotInputDefinition =
    "# robotiq_2f_gripper_control/Robotiq2FGripper_robot_input: the status registers of a Robotiq\n"
    "# 2F-85/140 (ros-industrial/robotiq); md5 17d49e32c00f4f2fb4fe664060553362 (checked by "
    "tests/sim/real_robot).\n"
    "uint8 gACT  # activation echo\n"
    "uint8 gGTO  # go-to echo\n"
    "uint8 gSTA  # 0 = reset, 1 = activating, 3 = activation complete\n"
    "uint8 gOBJ  # 0 = moving, 1 = stopped opening on an object, 2 = stopped closing on an object, "
    "3 = "
    "at the requested position (no object)\n"
    "uint8 gFLT  # fault code, 0 = none\n"
    "uint8 gPR   # echo of the requested position\n"
    "uint8 gPO   # actual position: 0 = open, 255 = closed\n"
    "uint8 gCU   # motor current, about 10 mA per count\n";

}  // namespace robotiq_2f_gripper_control

namespace ros::message_traits {

template <>
struct IsMessage<robotiq_2f_gripper_control::Robotiq2FGripper_robot_output> : TrueType {};
template <>
struct IsMessage<const robotiq_2f_gripper_control::Robotiq2FGripper_robot_output> : TrueType {};
template <>
struct IsFixedSize<robotiq_2f_gripper_control::Robotiq2FGripper_robot_output> : TrueType {};
template <>
struct IsFixedSize<const robotiq_2f_gripper_control::Robotiq2FGripper_robot_output> : TrueType {};
template <>
struct MD5Sum<robotiq_2f_gripper_control::Robotiq2FGripper_robot_output> {
  static const char* value() { return "481503a99d995d0e403b7ee708c6862c"; }
  static const char* value(const robotiq_2f_gripper_control::Robotiq2FGripper_robot_output&) {
    return value();
  }
  static const uint64_t static_value1 = 0x481503a99d995d0eULL;
  static const uint64_t static_value2 = 0x403b7ee708c6862cULL;
};
template <>
struct DataType<robotiq_2f_gripper_control::Robotiq2FGripper_robot_output> {
  static const char* value() { return "robotiq_2f_gripper_control/Robotiq2FGripper_robot_output"; }
  static const char* value(const robotiq_2f_gripper_control::Robotiq2FGripper_robot_output&) {
    return value();
  }
};
template <>
struct Definition<robotiq_2f_gripper_control::Robotiq2FGripper_robot_output> {
  static const char* value() { return robotiq_2f_gripper_control::kRobotOutputDefinition; }
  static const char* value(const robotiq_2f_gripper_control::Robotiq2FGripper_robot_output&) {
    return value();
  }
};

template <>
struct IsMessage<robotiq_2f_gripper_control::Robotiq2FGripper_robot_input> : TrueType {};
template <>
struct IsMessage<const robotiq_2f_gripper_control::Robotiq2FGripper_robot_input> : TrueType {};
template <>
struct IsFixedSize<robotiq_2f_gripper_control::Robotiq2FGripper_robot_input> : TrueType {};
template <>
struct IsFixedSize<const robotiq_2f_gripper_control::Robotiq2FGripper_robot_input> : TrueType {};
template <>
struct MD5Sum<robotiq_2f_gripper_control::Robotiq2FGripper_robot_input> {
  static const char* value() { return "17d49e32c00f4f2fb4fe664060553362"; }
  static const char* value(const robotiq_2f_gripper_control::Robotiq2FGripper_robot_input&) {
    return value();
  }
  static const uint64_t static_value1 = 0x17d49e32c00f4f2fULL;
  static const uint64_t static_value2 = 0xb4fe664060553362ULL;
};
template <>
struct DataType<robotiq_2f_gripper_control::Robotiq2FGripper_robot_input> {
  static const char* value() { return "robotiq_2f_gripper_control/Robotiq2FGripper_robot_input"; }
  static const char* value(const robotiq_2f_gripper_control::Robotiq2FGripper_robot_input&) {
    return value();
  }
};
template <>
struct Definition<robotiq_2f_gripper_control::Robotiq2FGripper_robot_input> {
  static const char* value() { return robotiq_2f_gripper_control::kRobotInputDefinition; }
  static const char* value(const robotiq_2f_gripper_control::Robotiq2FGripper_robot_input&) {
    return value();
  }
};

}  // namespace ros::message_traits

namespace ros::serialization {

// Field order is wire order, one byte each (as gencpp's allInOne).
template <>
struct Serializer<robotiq_2f_gripper_control::Robotiq2FGripper_robot_output> {
  template <typename Stream, typename T>
  inline static void allInOne(Stream& stream, T m) {
    stream.next(m.rACT);
    stream.next(m.rGTO);
    stream.next(m.rATR);
    stream.next(m.rPR);
    stream.next(m.rSP);
    stream.next(m.rFR);
  }
  ROS_DECLARE_ALLINONE_SERIALIZER
};

template <>
struct Serializer<robotiq_2f_gripper_control::Robotiq2FGripper_robot_input> {
  template <typename Stream, typename T>
  inline static void allInOne(Stream& stream, T m) {
    stream.next(m.gACT);
    stream.next(m.gGTO);
    stream.next(m.gSTA);
    stream.next(m.gOBJ);
    stream.next(m.gFLT);
    stream.next(m.gPR);
    stream.next(m.gPO);
    stream.next(m.gCU);
  }
  ROS_DECLARE_ALLINONE_SERIALIZER
};

}  // namespace ros::serialization
