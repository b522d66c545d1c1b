#include "engine/grasp/execution.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "engine/core/error.hpp"

namespace eta {
namespace {

// A camera 0.4 m from `target`, looking at it from `elevation_deg` above the table.
CameraPose Looking(const Eigen::Vector3d& target, double elevation_deg, double azimuth_deg = 0.0) {
  const double e = elevation_deg * std::numbers::pi / 180.0,
               a = azimuth_deg * std::numbers::pi / 180.0;
  const Eigen::Vector3d eye =
      target +
      0.4 * Eigen::Vector3d(-std::cos(e) * std::cos(a), -std::cos(e) * std::sin(a), std::sin(e));
  // A straight-down view needs another up vector than +Z.
  const Eigen::Vector3d up =
      elevation_deg > 89.0 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitZ();
  return CameraPose::LookAt(eye, target, up);
}

// The camera-frame grasp at the pixel where `target` projects, `width_px` wide at `angle`.
CameraGrasp GraspAt(const CameraPose& camera, const Eigen::Vector3d& target, double width_px,
                    double angle) {
  const Intrinsics k = Intrinsics::D435();
  const Eigen::Vector3d in_camera = camera.camera_to_world.inverse() * target;
  const auto pixel = ProjectCamera(k, in_camera);
  EXPECT_TRUE(pixel.has_value());
  const auto g =
      ToCameraGrasp({pixel->x(), pixel->y(), width_px, angle, 1.0, 0.0}, in_camera.z(), k);
  EXPECT_TRUE(g.has_value());
  return *g;
}

TEST(GraspExecution, TopDownViewKeepsTheCameraReading) {
  const Eigen::Vector3d target(0.5, 0.0, 0.02);
  const CameraPose camera = Looking(target, 90.0);
  const CameraGrasp g = GraspAt(camera, target, 40, 0.3);
  const WorldGrasp vertical = ExecutableGrasp(g, camera, GraspApproach::kVertical, 0.085);
  const WorldGrasp along = ExecutableGrasp(g, camera, GraspApproach::kCamera, 0.085);
  EXPECT_NEAR((vertical.centre - target).norm(), 0.0, 1e-9);
  EXPECT_NEAR((vertical.approach + Eigen::Vector3d::UnitZ()).norm(), 0.0, 1e-12);
  EXPECT_NEAR(std::abs(vertical.closing_axis.dot(along.closing_axis)), 1.0, 1e-9);
  EXPECT_NEAR(vertical.opening_m, g.metric_width, 1e-9);
}

TEST(GraspExecution, ObliqueViewCarriesTheClosingAxisOntoTheTable) {
  // Seen from 45 degrees, a closing line along the image's vertical runs along world x on the
  // table, and its image length is foreshortened by sin(45): the planar opening undoes that.
  const Eigen::Vector3d target(0.5, 0.0, 0.0);
  const CameraPose camera = Looking(target, 45.0);
  const CameraGrasp g = GraspAt(camera, target, 40, std::numbers::pi / 2 - 1e-9);
  const WorldGrasp w = ExecutableGrasp(g, camera, GraspApproach::kVertical, 0.2);
  EXPECT_NEAR(w.closing_axis.z(), 0.0, 1e-12);
  EXPECT_NEAR(std::abs(w.closing_axis.x()), 1.0, 1e-3);
  EXPECT_NEAR(w.opening_m, g.metric_width / std::sin(std::numbers::pi / 4), 0.03 * g.metric_width);
  // Across the image's horizontal the line stays along world y with the camera's opening.
  const CameraGrasp across = GraspAt(camera, target, 40, 0.0);
  const WorldGrasp h = ExecutableGrasp(across, camera, GraspApproach::kVertical, 0.2);
  EXPECT_NEAR(std::abs(h.closing_axis.y()), 1.0, 1e-6);
  EXPECT_NEAR(h.opening_m, across.metric_width, 1e-3 * across.metric_width);
  // The opening is capped at the gripper's.
  EXPECT_DOUBLE_EQ(ExecutableGrasp(g, camera, GraspApproach::kVertical, 0.01).opening_m, 0.01);
}

TEST(GraspExecution, HeightIsTheSeenSurfaceLessTheFingerDepthAboveTheTable) {
  GraspMotion motion;  // 15 mm finger depth, fingertips 12 mm past the TCP, 1 mm clearance
  WorldGrasp tall;
  tall.centre = {0.5, 0.0, 0.08};
  const GraspPoses high = PlanGraspPoses(tall, motion);
  EXPECT_NEAR(high.grasp.translation().z(), 0.08 - motion.insertion_m, 1e-12);
  EXPECT_NEAR(high.pre_grasp.translation().z(), high.grasp.translation().z() + 0.10, 1e-12);
  EXPECT_NEAR(high.lift.translation().z(), high.grasp.translation().z() + 0.10, 1e-12);
  // A 5 mm comb: the fingertips stop 1 mm above the table, so the pads straddle 1-5 mm.
  WorldGrasp flat;
  flat.centre = {0.5, 0.0, 0.005};
  const GraspPoses low = PlanGraspPoses(flat, motion);
  EXPECT_NEAR(low.grasp.translation().z() - motion.fingertip_reach_m, motion.table_clearance_m,
              1e-12);
  for (const auto& finger : FingerBoxCorners(low.grasp, 0.03, motion)) {
    for (int i = 4; i < 8; ++i) EXPECT_NEAR(finger[i].z(), motion.table_clearance_m, 1e-12);
  }
}

TEST(GraspExecution, HalfTurnTwinIsTriedWhenThePoseIsOutOfReach) {
  WorldGrasp g;
  g.centre = {0.5, 0.0, 0.03};
  g.closing_axis = Eigen::Vector3d::UnitX();
  const GraspMotion motion;
  // Reachable only with the closing axis along -x: the twin is returned.
  const auto twin = ReachableGraspPoses(
      g, motion, [](const Eigen::Isometry3d& tcp) { return tcp.linear().col(0).x() < 0.0; });
  ASSERT_TRUE(twin.has_value());
  EXPECT_NEAR(twin->grasp.linear().col(0).x(), -1.0, 1e-12);
  EXPECT_FALSE(ReachableGraspPoses(g, motion, [](const Eigen::Isometry3d&) { return false; }));
  // The lift is checked too: a ceiling just above the grasp refuses it.
  const double grasp_z = PlanGraspPoses(g, motion).grasp.translation().z();
  EXPECT_FALSE(ReachableGraspPoses(g, motion, [&](const Eigen::Isometry3d& tcp) {
    return tcp.translation().z() < grasp_z + 0.05;
  }));
  WorldGrasp broken = g;
  broken.centre.x() = std::nan("");
  EXPECT_FALSE(ReachableGraspPoses(broken, motion, [](const Eigen::Isometry3d&) { return true; }));
}

TEST(GraspExecution, NamesRoundTripAndBadNamesSayWhatIsAccepted) {
  for (GraspApproach a : {GraspApproach::kVertical, GraspApproach::kCamera}) {
    EXPECT_EQ(ParseGraspApproach(ToString(a)), a);
  }
  for (GraspResult r :
       {GraspResult::kNotExecuted, GraspResult::kUnreachable, GraspResult::kLifted,
        GraspResult::kClosedOnNothing, GraspResult::kOutsideFrictionCone, GraspResult::kSlipped}) {
    EXPECT_EQ(ParseGraspResult(ToString(r)), r);
  }
  try {
    ParseGraspApproach("sideways", "--approach");
    FAIL() << "accepted a bad name";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("--approach"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("vertical"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace eta
