#include "sim/world/physics_world.hpp"

#include <gtest/gtest.h>

#include <random>

#include "engine/core/error.hpp"
#include "sim/assets/primitives.hpp"
#include "sim/world/scene.hpp"

namespace eta::sim {
namespace {

TEST(PhysicsWorld, BoxSettlesOnTheTable) {
  SimScene scene;
  auto box = std::make_shared<TriangleMesh>(MakeBox(Eigen::Vector3f(0.03f, 0.02f, 0.015f)));
  const uint32_t id = scene.AddObject({"box", "box", box, {1, 1, 1}, 0.1, 0.8, nullptr}, 0.05,
                                      -0.02, Eigen::Matrix3d::Identity(), 0.05);
  const int steps = scene.Settle();
  EXPECT_LT(steps, 2400);
  const Eigen::Isometry3d pose = scene.ObjectPose(id);
  // Mesh origin is the box centre: resting at its half height (plus the 1 mm collision margin).
  EXPECT_NEAR(pose.translation().z(), 0.015, 0.0025);
  EXPECT_NEAR(pose.translation().x(), 0.05, 1e-3);
  EXPECT_NEAR(scene.ObjectBounds(id).min().z(), 0.0, 0.0025);
}

Eigen::Isometry3d DropTiltedObject() {
  SimScene scene;
  auto box = std::make_shared<TriangleMesh>(MakeBox(Eigen::Vector3f(0.05f, 0.01f, 0.02f)));
  const Eigen::Matrix3d tilt = (Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitX()) *
                                Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY()))
                                   .toRotationMatrix();
  const uint32_t id =
      scene.AddObject({"bar", "handle", box, {1, 1, 1}, 0.05, 0.6, nullptr}, 0, 0, tilt, 0.08);
  scene.Settle();
  return scene.ObjectPose(id);
}

TEST(PhysicsWorld, SameCallsGiveBitIdenticalPoses) {
  const Eigen::Isometry3d a = DropTiltedObject();
  const Eigen::Isometry3d b = DropTiltedObject();
  EXPECT_EQ(a.matrix(), b.matrix());
  // It fell over onto a face: the lowest point is on the table.
  EXPECT_LT(a.translation().z(), 0.03);
}

TEST(PhysicsWorld, TeleportedKinematicBodyDoesNotDragItsJointChild) {
  // A kinematic palm with a finger on a prismatic joint, both teleported 0.5 m: the next step must
  // not treat the jump as a velocity (as one, it flings the finger tens of centimetres).
  PhysicsWorld world;
  const Eigen::Isometry3d start(Eigen::Translation3d(0.3, 0.0, 0.4));
  const int palm = world.AddBox(Eigen::Vector3d(0.05, 0.02, 0.02), 0.0, 0.8, start);
  world.SetKinematic(palm, true);
  const Eigen::Isometry3d finger_in_palm(Eigen::Translation3d(0.03, 0.0, -0.04));
  const int finger =
      world.AddBox(Eigen::Vector3d(0.006, 0.011, 0.022), 0.05, 1.2, start * finger_in_palm);
  const int joint =
      world.AddPrismaticJoint(palm, finger, Eigen::Isometry3d(Eigen::Translation3d(0, 0, -0.04)),
                              Eigen::Isometry3d::Identity(), 0.006, 0.05);
  world.DriveJoint(joint, 0.0, 40.0);
  world.Step(10);
  const Eigen::Isometry3d target(Eigen::Translation3d(-0.1, 0.2, 0.1));
  world.SetPose(palm, target);
  world.SetPose(finger, target * finger_in_palm);
  world.MoveKinematic(palm, target);
  world.Step();
  EXPECT_LT((world.Pose(finger).translation() - (target * finger_in_palm).translation()).norm(),
            0.002);
  EXPECT_LT(world.State(palm).linear_velocity.norm(), 0.01);
}

TEST(PhysicsWorld, DenseHullIsCappedButKeepsItsShape) {
  // 2048 vertices become at most 96 collision points; the ball still rests on its radius (the
  // sampled hull lies inside the sphere: 0.6 mm low here).
  SimScene scene;
  auto ball =
      std::make_shared<TriangleMesh>(MakeEllipsoid(Eigen::Vector3f(0.03f, 0.03f, 0.03f), 64, 32));
  ASSERT_GT(ball->positions.size(), 1000u);
  const uint32_t id = scene.AddObject({"ball", "round", ball, {1, 1, 1}, 0.1, 0.8, nullptr}, 0, 0,
                                      Eigen::Matrix3d::Identity(), 0.05);
  scene.Settle();
  EXPECT_NEAR(scene.ObjectPose(id).translation().z(), 0.03, 0.001);
}

TEST(PhysicsWorld, ConvexMeshCentreOfMassOffsetIsRespected) {
  PhysicsWorld world;
  TriangleMesh mesh = MakeBox(Eigen::Vector3f(0.02f, 0.02f, 0.02f));
  for (auto& p : mesh.positions) p.z() += 0.02f;  // origin at the bottom face
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = Eigen::Vector3d(0.1, 0.2, 0.3);
  const int body = world.AddConvexMesh(mesh, 0.1, 0.5, pose, "bottom-origin box");
  EXPECT_NEAR((world.Pose(body).translation() - pose.translation()).norm(), 0.0, 1e-6);
  EXPECT_NEAR(world.CentreOfMassOffset(body).z(), 0.02, 1e-6);
}

TEST(PhysicsWorld, BadBodiesAreRejectedWithContext) {
  PhysicsWorld world;
  TriangleMesh empty;
  try {
    world.AddConvexMesh(empty, 0.1, 0.5, Eigen::Isometry3d::Identity(), "missing_mesh.obj");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("missing_mesh.obj"), std::string::npos);
  }
  EXPECT_THROW(world.AddConvexMesh(MakeBox(Eigen::Vector3f::Constant(0.01f)), -1.0, 0.5,
                                   Eigen::Isometry3d::Identity(), "neg"),
               Error);
  EXPECT_THROW(world.Pose(17), Error);
  EXPECT_THROW(world.AddBox(Eigen::Vector3d(0, 1, 1), 0, 0.5, Eigen::Isometry3d::Identity()),
               Error);
  PhysicsSettings too_few;
  too_few.max_hull_vertices = 3;  // no hull has fewer than 4 points
  try {
    PhysicsWorld refused(too_few);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("max_hull_vertices"), std::string::npos);
  }
}

}  // namespace
}  // namespace eta::sim
