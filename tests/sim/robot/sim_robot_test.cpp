#include "sim/robot/sim_robot.hpp"

#include <gtest/gtest.h>

#include <numbers>
#include <tuple>

#include "sim/gl/context.hpp"

namespace eta::sim {
namespace {

WorldGrasp TopDownGrasp(const Eigen::Vector3d& centre, double opening, double yaw = 0.0) {
  WorldGrasp g;
  g.centre = centre;
  g.approach = -Eigen::Vector3d::UnitZ();
  g.closing_axis = Eigen::Vector3d(std::cos(yaw), std::sin(yaw), 0.0);
  g.opening_m = opening;
  return g;
}

struct BoxScene {
  SimScene scene;
  uint32_t box = 0;
  explicit BoxScene(const Eigen::Vector3f& half = {0.02f, 0.03f, 0.025f}) {
    auto mesh = std::make_shared<TriangleMesh>(MakeBox(half));
    box = scene.AddObject({"box", "box", mesh, {0.8f, 0.2f, 0.2f}, 0.08, 0.9, nullptr}, 0.0, 0.0);
    scene.Settle();
  }
};

TEST(SimRobot, TopDownGraspAcrossTheNarrowSideLiftsTheBox) {
  BoxScene s;
  SimRobot robot(s.scene);
  const Eigen::Vector3d top = s.scene.ObjectBounds(s.box).center() +
                              Eigen::Vector3d(0, 0, s.scene.ObjectBounds(s.box).sizes().z() / 2);
  const WorldGrasp grasp = TopDownGrasp(top, 0.04);
  ASSERT_TRUE(robot.GraspReachable(grasp));
  const GraspOutcome outcome = robot.ExecuteGrasp(grasp);
  EXPECT_TRUE(outcome.attempted);
  EXPECT_TRUE(outcome.success) << outcome.message << " lifted " << outcome.lifted_m;
  EXPECT_GT(outcome.lifted_m, 0.08);
  EXPECT_NEAR(outcome.finger_gap_m, 0.04, 0.004);  // closed on the 4 cm side
  EXPECT_EQ(outcome.result, GraspResult::kLifted);
}

TEST(SimRobot, GraspBesideTheObjectClosesOnNothing) {
  BoxScene s;
  SimRobot robot(s.scene);
  const GraspOutcome outcome = robot.ExecuteGrasp(TopDownGrasp({0.15, 0.1, 0.02}, 0.03));
  EXPECT_TRUE(outcome.attempted);
  EXPECT_FALSE(outcome.success);
  EXPECT_LT(outcome.finger_gap_m, 0.002);
  EXPECT_LT(outcome.lifted_m, 0.01);
  EXPECT_EQ(outcome.result, GraspResult::kClosedOnNothing) << outcome.message;
}

TEST(SimRobot, TooWideObjectIsNotHeld) {
  BoxScene s({0.05f, 0.05f, 0.02f});  // 10 cm: wider than the 8.5 cm opening
  SimRobot robot(s.scene);
  const GraspOutcome outcome = robot.ExecuteGrasp(TopDownGrasp({0, 0, 0.04}, 0.10));
  EXPECT_FALSE(outcome.attempted);  // refused before moving: opening beyond the gripper
  EXPECT_FALSE(outcome.success);
  EXPECT_EQ(outcome.result, GraspResult::kUnreachable);
}

// The hold is limited by friction: the weld that carries the object breaks above 2 mu F dt.
GraspOutcome GraspBoxWithFriction(double friction) {
  SimScene scene;
  auto mesh = std::make_shared<TriangleMesh>(MakeBox(Eigen::Vector3f(0.02f, 0.03f, 0.025f)));
  const uint32_t id =
      scene.AddObject({"box", "box", mesh, {0.8f, 0.2f, 0.2f}, 0.08, friction, nullptr}, 0, 0);
  scene.Settle();
  SimRobot robot(scene);
  return robot.ExecuteGrasp(TopDownGrasp({0, 0, scene.ObjectBounds(id).max().z()}, 0.04));
}

TEST(SimRobot, FrictionLimitsTheHold) {
  const GraspOutcome grippy = GraspBoxWithFriction(0.9);
  EXPECT_TRUE(grippy.success) << grippy.message;
  const GraspOutcome frictionless = GraspBoxWithFriction(0.0);
  EXPECT_TRUE(frictionless.attempted);
  EXPECT_FALSE(frictionless.success) << frictionless.message;
  EXPECT_LT(frictionless.lifted_m, 0.05);
  // Squeezed out from between the fingers, or never squeezed at all.
  EXPECT_NE(frictionless.result, GraspResult::kLifted);
  EXPECT_NE(frictionless.result, GraspResult::kUnreachable);
}

// Planar execution of thin flat objects (docs/method.md §1): the seen surface of a 5 mm bar less
// the finger depth is below the table, so the fingertips stop 1 mm above it and the pads pinch
// the bar's 1-5 mm band. With the Bullet gripper's former 3 mm clearance only 2 mm of pad met it.
TEST(SimRobot, PlanarGraspPinchesAThinBarLyingFlat) {
  for (double yaw : {0.0, 0.7, 1.4}) {
    SimScene scene;
    auto mesh = std::make_shared<TriangleMesh>(MakeBox(Eigen::Vector3f(0.09f, 0.011f, 0.0025f)));
    const uint32_t id =
        scene.AddObject({"bar", "handle", mesh, {0.3f, 0.3f, 0.3f}, 0.03, 0.5, nullptr}, 0, 0,
                        Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix());
    scene.Settle();
    SimRobot robot(scene);
    const Eigen::Vector3d top(0, 0, scene.ObjectBounds(id).max().z());
    // Across the 22 mm width: the bar's long axis turned by yaw, the closing axis across it.
    const GraspOutcome outcome =
        robot.ExecuteGrasp(TopDownGrasp(top, 0.022, yaw + std::numbers::pi / 2));
    EXPECT_EQ(outcome.result, GraspResult::kLifted) << "yaw " << yaw << ": " << outcome.message;
    EXPECT_NEAR(outcome.finger_gap_m, 0.022, 0.004);
  }
}

// The same grasp in the same scene gives the same outcome to the last bit: the simulation has no
// wall-clock or thread-count dependence (docs/method.md §1, "Determinism").
TEST(SimRobot, SameGraspSameOutcomeToTheBit) {
  const auto attempt = [] {
    SimScene scene;
    auto mesh = std::make_shared<TriangleMesh>(MakeBox(Eigen::Vector3f(0.02f, 0.03f, 0.025f)));
    const uint32_t id =
        scene.AddObject({"box", "box", mesh, {0.8f, 0.2f, 0.2f}, 0.08, 0.9, nullptr}, 0.004, -0.003,
                        Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()).toRotationMatrix());
    scene.Settle();
    SimRobot robot(scene);
    const GraspOutcome outcome = robot.ExecuteGrasp(
        TopDownGrasp({0.01, -0.005, scene.ObjectBounds(id).max().z()}, 0.045, 0.35));
    return std::make_tuple(outcome.result, outcome.lifted_m, outcome.finger_gap_m,
                           scene.ObjectPose(id).translation().x());
  };
  const auto first = attempt();
  const auto second = attempt();
  EXPECT_EQ(std::get<0>(first), std::get<0>(second));
  EXPECT_EQ(std::get<1>(first), std::get<1>(second));
  EXPECT_EQ(std::get<2>(first), std::get<2>(second));
  EXPECT_EQ(std::get<3>(first), std::get<3>(second));
}

TEST(SimRobot, UnreachablePosesAreReported) {
  BoxScene s;
  SimRobot robot(s.scene);
  EXPECT_FALSE(robot.GraspReachable(TopDownGrasp({2.0, 0, 0.02}, 0.03)));
  EXPECT_EQ(robot.ExecuteGrasp(TopDownGrasp({2.0, 0, 0.02}, 0.03)).result,
            GraspResult::kUnreachable);
  const CameraPose far = CameraPose::LookAt({3.0, 0, 1.0}, {0, 0, 0});
  EXPECT_FALSE(robot.CameraPoseReachable(far));
  EXPECT_FALSE(robot.MoveCameraTo(far).ok);
  const CameraPose near = CameraPose::LookAt({0.0, -0.15, 0.35}, {0, 0, 0});
  EXPECT_TRUE(robot.CameraPoseReachable(near));
  const MotionResult moved = robot.MoveCameraTo(near);
  ASSERT_TRUE(moved.ok) << moved.message;
  // The arm's camera is exactly where it was asked to be.
  const auto& reached = static_cast<SimCamera&>(robot.camera()).pose();
  EXPECT_NEAR((reached.camera_to_world.matrix() - near.camera_to_world.matrix()).norm(), 0.0, 1e-6);
}

TEST(SimRobot, WristCameraSeesTheObjectWithExactMask) {
  auto context = CreateHeadlessContext();
  BoxScene s;
  SimRobot robot(s.scene);
  ASSERT_TRUE(robot.MoveCameraTo(CameraPose::LookAt({0.05, -0.2, 0.35}, {0, 0, 0.02})).ok);
  const Frame frame = robot.camera().Capture();
  ASSERT_TRUE(frame.has_instance_ids());
  EXPECT_GT(cv::countNonZero(frame.instance_ids == static_cast<int>(s.box)), 1500);
  // Depth at the image centre is the distance along the optical axis to the box (~0.4 m).
  EXPECT_GT(frame.depth.at<float>(240, 320), 0.3f);
  EXPECT_LT(frame.depth.at<float>(240, 320), 0.45f);
  EXPECT_EQ(frame.sequence, 0);
  EXPECT_EQ(robot.camera().Capture().sequence, 1);
}

TEST(SimRobot, DepthNoiseIsSeededAndPlausible) {
  auto context = CreateHeadlessContext();
  BoxScene s;
  SimRobotSettings settings;
  settings.depth_noise.enabled = true;
  settings.seed = 5;
  SimRobot robot(s.scene, settings);
  ASSERT_TRUE(robot.MoveCameraTo(CameraPose::LookAt({0.0, -0.2, 0.4}, {0, 0, 0.02})).ok);
  const Frame a = robot.camera().Capture();
  SimRobot robot2(s.scene, settings);
  ASSERT_TRUE(robot2.MoveCameraTo(CameraPose::LookAt({0.0, -0.2, 0.4}, {0, 0, 0.02})).ok);
  const Frame b = robot2.camera().Capture();
  EXPECT_EQ(cv::norm(a.depth, b.depth, cv::NORM_INF), 0.0);  // same seed, same pose
  // The same pose again after other pictures: the same noise (a view's picture does not depend
  // on the order the views are visited in); another seed: other noise.
  ASSERT_TRUE(robot2.MoveCameraTo(CameraPose::LookAt({0.03, -0.2, 0.4}, {0, 0, 0.02})).ok);
  robot2.camera().Capture();
  ASSERT_TRUE(robot2.MoveCameraTo(CameraPose::LookAt({0.0, -0.2, 0.4}, {0, 0, 0.02})).ok);
  const Frame again = robot2.camera().Capture();
  EXPECT_EQ(cv::norm(a.depth, again.depth, cv::NORM_INF), 0.0);
  SimRobotSettings other_seed = settings;
  other_seed.seed = 6;
  SimRobot robot3(s.scene, other_seed);
  ASSERT_TRUE(robot3.MoveCameraTo(CameraPose::LookAt({0.0, -0.2, 0.4}, {0, 0, 0.02})).ok);
  EXPECT_GT(cv::norm(a.depth, robot3.camera().Capture().depth, cv::NORM_L1), 0.0);
  // Quantised to millimetres, and some holes at the box edges.
  const float z = a.depth.at<float>(240, 320);
  EXPECT_NEAR(z * 1000.0f, std::round(z * 1000.0f), 1e-3);
  const int holes_on_object =
      cv::countNonZero((a.depth == 0) & (a.instance_ids == static_cast<int>(s.box)));
  EXPECT_GT(holes_on_object, 10);
}

}  // namespace
}  // namespace eta::sim
