// The ROS backend's parts that need no master: the Robotiq message md5 sums (recomputed from the
// .msg files with genmsg's rule and compared with the sums the real package publishes), the
// serialisation layout, image and camera-info conversion, the config reader and the safety gate.
// C++17 like sim/real_robot (Debian's message headers).
#include <gtest/gtest.h>
#include <ros/serialization.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <std_msgs/UInt8.h>

#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>

#include "engine/core/error.hpp"
#include "sim/real_robot/motion_gate.hpp"
#include "sim/real_robot/msg_md5.hpp"
#include "sim/real_robot/robotiq_msgs.hpp"
#include "sim/real_robot/ros_camera.hpp"
#include "sim/real_robot/ros_config.hpp"

namespace eta::ros1 {
namespace {

using robotiq_2f_gripper_control::Robotiq2FGripper_robot_input;
using robotiq_2f_gripper_control::Robotiq2FGripper_robot_output;

// The sums robotiq_2f_gripper_control's generated code carries (ros-industrial/robotiq, e.g. its
// gennodejs output): looked up, not computed here.
constexpr const char* kPublishedOutputMd5 = "481503a99d995d0e403b7ee708c6862c";
constexpr const char* kPublishedInputMd5 = "17d49e32c00f4f2fb4fe664060553362";

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in) << path;
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(RosMessages, Md5MatchesTheRfcVectors) {
  EXPECT_EQ(Md5Hex(""), "d41d8cd98f00b204e9800998ecf8427e");
  EXPECT_EQ(Md5Hex("abc"), "900150983cd24fb0d6963f7d28e17f72");
  EXPECT_EQ(
      Md5Hex("12345678901234567890123456789012345678901234567890123456789012345678901234567890"),
      "57edf4a22be3c955ac49da2e2107b67a");
}

TEST(RosMessages, Md5RuleMatchesRosForStandardMessages) {
  // std_msgs sums from Debian's generated headers: the genmsg rule reproduced on known inputs.
  EXPECT_EQ(RosMessageMd5("uint8 data\n"), ros::message_traits::MD5Sum<std_msgs::UInt8>::value());
  EXPECT_EQ(RosMessageMd5("# a comment\nfloat64   data   # trailing\n\n"),
            "fdb28210bfa9d7c91146260178d9a584");
  EXPECT_EQ(RosMd5Text("int32 X=123 # c\nint32 y\nstring S=a # kept\n"),
            "int32 X=123\nstring S=a # kept\nint32 y");
  EXPECT_THROW(RosMessageMd5("std_msgs/Header header\n"), Error);
}

TEST(RosMessages, RobotiqSumsEqualThePublishedOnesAndTheComputedOnes) {
  const std::string output_msg = ReadFile(ETA_ROS_MSG_DIR "/Robotiq2FGripper_robot_output.msg");
  const std::string input_msg = ReadFile(ETA_ROS_MSG_DIR "/Robotiq2FGripper_robot_input.msg");
  // The header carries the .msg text byte for byte.
  EXPECT_EQ(output_msg, ros::message_traits::Definition<Robotiq2FGripper_robot_output>::value());
  EXPECT_EQ(input_msg, ros::message_traits::Definition<Robotiq2FGripper_robot_input>::value());
  // Computed with genmsg's rule from the carried definitions...
  EXPECT_EQ(RosMessageMd5(output_msg), kPublishedOutputMd5);
  EXPECT_EQ(RosMessageMd5(input_msg), kPublishedInputMd5);
  // ...equal to what the C++ types announce on the wire.
  EXPECT_EQ(std::string(ros::message_traits::MD5Sum<Robotiq2FGripper_robot_output>::value()),
            kPublishedOutputMd5);
  EXPECT_EQ(std::string(ros::message_traits::MD5Sum<Robotiq2FGripper_robot_input>::value()),
            kPublishedInputMd5);
  EXPECT_EQ(std::string(ros::message_traits::DataType<Robotiq2FGripper_robot_input>::value()),
            "robotiq_2f_gripper_control/Robotiq2FGripper_robot_input");
  char hex[17];
  std::snprintf(hex, sizeof(hex), "%016llx",
                static_cast<unsigned long long>(
                    ros::message_traits::MD5Sum<Robotiq2FGripper_robot_output>::static_value1));
  EXPECT_EQ(std::string(hex), std::string(kPublishedOutputMd5).substr(0, 16));
}

TEST(RosMessages, RobotiqRegistersSerialiseInFieldOrder) {
  Robotiq2FGripper_robot_input in;
  in.gACT = 1, in.gGTO = 2, in.gSTA = 3, in.gOBJ = 4, in.gFLT = 5, in.gPR = 6, in.gPO = 7,
  in.gCU = 8;
  EXPECT_EQ(ros::serialization::serializationLength(in), 8u);
  uint8_t buffer[8];
  ros::serialization::OStream out(buffer, sizeof(buffer));
  ros::serialization::serialize(out, in);
  for (int i = 0; i < 8; ++i) EXPECT_EQ(buffer[i], i + 1);
  Robotiq2FGripper_robot_input back;
  ros::serialization::IStream stream(buffer, sizeof(buffer));
  ros::serialization::deserialize(stream, back);
  EXPECT_EQ(back.gOBJ, 4);
  EXPECT_EQ(back.gCU, 8);
  Robotiq2FGripper_robot_output command;
  EXPECT_EQ(ros::serialization::serializationLength(command), 6u);
}

TEST(RosCameraConversion, EncodingsAndIntrinsics) {
  sensor_msgs::Image bgr;
  bgr.width = 2, bgr.height = 1, bgr.encoding = "bgr8", bgr.step = 8;  // padded rows
  bgr.data = {10, 20, 30, 40, 50, 60, 0, 0};
  const cv::Mat rgb = ImageToRgb(bgr, "rgb");
  EXPECT_EQ(rgb.at<cv::Vec3b>(0, 0), cv::Vec3b(30, 20, 10));
  EXPECT_EQ(rgb.at<cv::Vec3b>(0, 1), cv::Vec3b(60, 50, 40));
  sensor_msgs::Image mm;
  mm.width = 2, mm.height = 1, mm.encoding = "16UC1", mm.step = 4;
  const uint16_t values[2] = {523, 0};
  mm.data.resize(4);
  std::memcpy(mm.data.data(), values, 4);
  const cv::Mat depth = ImageToDepthMetres(mm, "depth");
  EXPECT_FLOAT_EQ(depth.at<float>(0, 0), 0.523f);
  EXPECT_EQ(depth.at<float>(0, 1), 0.0f);  // no reading stays no reading
  mm.encoding = "8UC1";
  EXPECT_THROW(ImageToDepthMetres(mm, "depth"), Error);
  mm.encoding = "16UC1";
  mm.data.resize(3);
  EXPECT_THROW(ImageToDepthMetres(mm, "depth"), Error);
  sensor_msgs::CameraInfo info;
  info.width = 640, info.height = 480;
  info.K = {612.0, 0, 321.5, 0, 611.0, 239.0, 0, 0, 1};
  const Intrinsics k = IntrinsicsFromCameraInfo(info, "info");
  EXPECT_EQ(k.fx, 612.0);
  EXPECT_EQ(k.fy, 611.0);
  EXPECT_EQ(k.cx, 321.5);
  EXPECT_EQ(k.cy, 239.0);
}

TEST(RosConfig, RoundTripsAndRejectsUnknownOrBadKeys) {
  RosRobotConfig config;
  EXPECT_TRUE(config.dry_run);  // the default until a config disables it
  config.topics.goal = "/ur/goal";
  config.feedback = FeedbackKind::kJointState;
  config.workspace =
      Eigen::AlignedBox3d(Eigen::Vector3d(-0.3, -0.3, 0.01), Eigen::Vector3d(0.3, 0.3, 0.6));
  config.speed_scaling = 0.1;
  const RosRobotConfig back = RosRobotConfigFromJson(ToJson(config), "test");
  EXPECT_EQ(back.topics.goal, "/ur/goal");
  EXPECT_EQ(back.feedback, FeedbackKind::kJointState);
  EXPECT_TRUE(back.workspace.min().isApprox(config.workspace.min()));
  EXPECT_TRUE(back.base_to_world.isApprox(config.base_to_world));
  EXPECT_EQ(back.speed_scaling, 0.1);
  EXPECT_THROW(RosRobotConfigFromJson({{"dryrun", false}}, "test"), Error);
  EXPECT_THROW(RosRobotConfigFromJson({{"speed_scaling", 1.5}}, "test"), Error);
  EXPECT_THROW(
      RosRobotConfigFromJson({{"workspace", {{"min", {0, 0, 0}}, {"max", {0, 1, 1}}}}}, "test"),
      Error);
  EXPECT_THROW(RosRobotConfigFromJson({{"topics", {{"rgb", 3}}}}, "test"), Error);
  EXPECT_FALSE(RosRobotConfigFromJson({{"dry_run", false}}, "test").dry_run);
}

TEST(MotionGate, BoxAndIkDecideAndTheReasonSaysWhich) {
  RosRobotConfig config;
  const MotionGate gate(config);
  const JointVector seed = config.home_joints;
  const Eigen::Isometry3d home = gate.arm().Forward(seed) * gate.arm().flange_to_tcp().inverse();
  const GateResult ok = gate.Check(home, seed);
  ASSERT_TRUE(ok.pose) << ok.reason;
  EXPECT_TRUE(ok.pose->joints().isApprox(seed, 1e-6));
  Eigen::Isometry3d below = home;
  below.translation().z() = -0.05;
  const GateResult r = gate.Check(below, seed);
  EXPECT_FALSE(r.pose);
  EXPECT_NE(r.reason.find("outside the workspace"), std::string::npos) << r.reason;
  Eigen::Isometry3d nan = home;
  nan.translation().x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(gate.Check(nan, seed).pose);
  // Inside the box but beyond the UR5e's reach from its base (0.6 m behind the table centre).
  RosRobotConfig wide = config;
  wide.workspace = Eigen::AlignedBox3d(Eigen::Vector3d(-3, -3, -3), Eigen::Vector3d(3, 3, 3));
  Eigen::Isometry3d far = home;
  far.translation() = Eigen::Vector3d(1.5, 0, 0.3);
  const GateResult unreachable = MotionGate(wide).Check(far, seed);
  EXPECT_FALSE(unreachable.pose);
  EXPECT_NE(unreachable.reason.find("IK"), std::string::npos);
}

TEST(MotionGate, NothingOutsideTheBoxPassesOverRandomPoses) {
  RosRobotConfig config;
  const MotionGate gate(config);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.2, 1.2);
  std::normal_distribution<double> g;
  int passed = 0;
  for (int i = 0; i < 10000; ++i) {
    const Eigen::Isometry3d flange =
        Eigen::Translation3d(u(rng), u(rng), u(rng) + 0.4) *
        Eigen::Quaterniond(Eigen::Vector4d(g(rng), g(rng), g(rng), g(rng)).normalized());
    const GateResult r = gate.Check(flange, config.home_joints);
    if (!r.pose) continue;
    ++passed;
    ASSERT_TRUE(config.workspace.contains(flange.translation()));
    ASSERT_TRUE(config.workspace.contains((flange * gate.arm().flange_to_tcp()).translation()));
  }
  EXPECT_GT(passed, 50);
}

}  // namespace
}  // namespace eta::ros1
