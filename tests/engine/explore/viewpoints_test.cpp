#include "engine/explore/viewpoints.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>

#include "engine/core/error.hpp"

namespace eta {
namespace {

constexpr double kPi = std::numbers::pi;

// A wrist camera 7 cm off the flange axis, 3 cm forward, looking along the tool direction.
Eigen::Isometry3d WristCameraMount() {
  Eigen::Isometry3d mount = Eigen::Isometry3d::Identity();
  mount.translation() = Eigen::Vector3d(0.0, -0.07, 0.03);
  return mount;
}

JointVector HomeSeed() {
  JointVector q;
  q << 0.0, -kPi / 2, kPi / 2, -kPi / 2, -kPi / 2, 0.0;
  return q;
}

TEST(Viewpoints, TwelveViewsInFourGroupsOfThree) {
  const ViewpointSettings settings;
  EXPECT_EQ(settings.viewpoint_count(), 12);
  const Eigen::Vector3d centre(0.5, 0.1, 0.02);
  const auto views = MakeViewpoints(settings, centre);
  ASSERT_EQ(views.size(), 12u);
  for (int i = 0; i < 12; ++i) {
    const Viewpoint& v = views[i];
    EXPECT_EQ(v.index, i);
    EXPECT_EQ(v.group, i / 3);
    EXPECT_EQ(v.slot, i % 3);
    // On the sphere, looking at the centre, the rotation orthonormal.
    EXPECT_NEAR((v.pose.position() - centre).norm(), settings.radius_m, 1e-12);
    EXPECT_NEAR((v.pose.optical_axis() - (centre - v.pose.position()).normalized()).norm(), 0.0,
                1e-12);
    EXPECT_NEAR((v.pose.camera_to_world.linear().transpose() * v.pose.camera_to_world.linear() -
                 Eigen::Matrix3d::Identity())
                    .norm(),
                0.0, 1e-12);
    EXPECT_GT(v.pose.camera_to_world.linear().determinant(), 0.0);
    // The object centre projects to the principal point.
    const auto pixel = ProjectWorld(Intrinsics::D435(), v.pose, centre);
    ASSERT_TRUE(pixel.has_value());
    EXPECT_NEAR(pixel->x(), 320.0, 1e-9);
    EXPECT_NEAR(pixel->y(), 240.0, 1e-9);
    // Image up (-y camera axis) has a non-negative world z: the scene is not upside down.
    EXPECT_GE(-v.pose.camera_to_world.linear().col(1).z(), -1e-12);
    // Elevation and azimuth within the configured ranges.
    EXPECT_GE(v.elevation_rad, settings.elevation_min_deg * kPi / 180 - 1e-12);
    EXPECT_LE(v.elevation_rad, settings.elevation_max_deg * kPi / 180 + 1e-12);
    EXPECT_GE(v.azimuth_rad, settings.azimuth_min_deg * kPi / 180);
    EXPECT_LE(v.azimuth_rad, settings.azimuth_max_deg * kPi / 180);
  }
  // Coarse groups = azimuth sectors: every view of group g lies inside its 45 degree sector,
  // and the trajectory sweeps the range in equal steps.
  for (const Viewpoint& v : views) {
    const double sector_lo = (90.0 + 45.0 * v.group) * kPi / 180;
    EXPECT_GT(v.azimuth_rad, sector_lo);
    EXPECT_LT(v.azimuth_rad, sector_lo + 45.0 * kPi / 180);
    if (v.index > 0) {
      EXPECT_NEAR(v.azimuth_rad - views[v.index - 1].azimuth_rad, 15.0 * kPi / 180, 1e-12);
    }
  }
  // Within a group: highest elevation first.
  EXPECT_NEAR(views[0].elevation_rad, 75.0 * kPi / 180, 1e-12);
  EXPECT_NEAR(views[1].elevation_rad, 60.0 * kPi / 180, 1e-12);
  EXPECT_NEAR(views[2].elevation_rad, 45.0 * kPi / 180, 1e-12);
}

TEST(Viewpoints, StraightDownIsWellDefined) {
  ViewpointSettings s;
  s.observation_groups = 2;
  s.views_per_group = 1;
  s.elevation_min_deg = s.elevation_max_deg = 90.0;
  const auto views = MakeViewpoints(s, Eigen::Vector3d::Zero());
  ASSERT_EQ(views.size(), 2u);
  for (const Viewpoint& v : views) {
    EXPECT_TRUE(v.pose.camera_to_world.matrix().allFinite());
    EXPECT_NEAR(v.pose.optical_axis().z(), -1.0, 1e-12);
  }
}

TEST(Viewpoints, SettingsJsonRoundTripAndValidation) {
  ViewpointSettings s;
  s.observation_groups = 3;
  s.views_per_group = 5;
  s.radius_m = 0.55;
  s.azimuth_min_deg = -30;
  const ViewpointSettings back = ViewpointSettingsFromJson(ToJson(s));
  EXPECT_EQ(back.observation_groups, 3);
  EXPECT_EQ(back.views_per_group, 5);
  EXPECT_DOUBLE_EQ(back.radius_m, 0.55);
  EXPECT_DOUBLE_EQ(back.azimuth_min_deg, -30);
  EXPECT_EQ(ViewpointSettingsFromJson(nlohmann::json::object()).viewpoint_count(), 12);

  auto expect_kind = [](const nlohmann::json& j, ErrorKind kind) {
    try {
      ViewpointSettingsFromJson(j);
      ADD_FAILURE() << "accepted " << j.dump();
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), kind) << e.what();
    }
  };
  expect_kind({{"radius_m", "far"}}, ErrorKind::kParse);
  expect_kind({{"radius_m", -1.0}}, ErrorKind::kInvalid);
  expect_kind({{"views_per_group", 0}}, ErrorKind::kInvalid);
  expect_kind({{"elevation_min_deg", 80.0}, {"elevation_max_deg", 40.0}}, ErrorKind::kInvalid);
  expect_kind(nlohmann::json::array(), ErrorKind::kParse);
  EXPECT_THROW(MakeViewpoints(s, Eigen::Vector3d(NAN, 0, 0)), Error);
}

TEST(Viewpoints, DefaultCapIsReachableByTheUr5eWristCamera) {
  // Base at the world origin, object 55 cm in front of it on +x. (At 45 cm the lowest view
  // near the base puts the wrist centre within d4 of the base axis: measured unreachable.)
  const ArmKinematics arm;
  const auto views = MakeViewpoints(ViewpointSettings{}, Eigen::Vector3d(0.55, 0.0, 0.03));
  const ViewpointReachReport report =
      CheckViewpointReachability(views, arm, WristCameraMount(), HomeSeed());
  ASSERT_EQ(report.views.size(), 12u);
  EXPECT_TRUE(report.all_reachable()) << report.unreachable.size() << " unreachable";
  for (const ViewpointReach& r : report.views) {
    ASSERT_TRUE(r.joints.has_value());
    EXPECT_TRUE(arm.limits().Contains(*r.joints));
    // The camera lands where the viewpoint asks.
    const Eigen::Isometry3d camera = arm.FlangeInBase(*r.joints) * WristCameraMount();
    EXPECT_LT((camera.translation() - views[r.index].pose.position()).norm(), 1e-6);
  }
}

TEST(Viewpoints, ReachabilityFollowsTheArmBasePose) {
  // The same object and cap, but the arm moved and turned: the check works in the world frame.
  ArmKinematics arm;
  Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
  base.translate(Eigen::Vector3d(1.0, 2.0, -0.1));
  base.rotate(Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitZ()));  // base x axis = world y
  arm.set_base_to_world(base);
  ViewpointSettings s;  // base now on the -y side of the object: sweep azimuths around -90
  s.azimuth_min_deg = 180.0;
  s.azimuth_max_deg = 360.0;
  const auto views = MakeViewpoints(s, Eigen::Vector3d(1.0, 2.55, -0.07));
  const auto report = CheckViewpointReachability(views, arm, WristCameraMount(), HomeSeed());
  EXPECT_TRUE(report.all_reachable()) << report.unreachable.size() << " unreachable";
  const auto same_but_unmoved =
      CheckViewpointReachability(views, ArmKinematics{}, WristCameraMount(), HomeSeed());
  EXPECT_EQ(same_but_unmoved.unreachable.size(), 12u);
}

TEST(Viewpoints, ReportsUnreachableViewpoints) {
  const ArmKinematics arm;
  // Too far: nothing reachable.
  const auto far = MakeViewpoints(ViewpointSettings{}, Eigen::Vector3d(2.0, 0.0, 0.0));
  const auto far_report = CheckViewpointReachability(far, arm, WristCameraMount(), HomeSeed());
  EXPECT_EQ(far_report.unreachable.size(), 12u);
  // At the edge of the workspace only the views on the base side are reachable.
  ViewpointSettings wide;
  wide.azimuth_min_deg = 0.0;
  wide.azimuth_max_deg = 360.0;
  const auto edge = MakeViewpoints(wide, Eigen::Vector3d(0.75, 0.0, 0.0));
  const auto edge_report = CheckViewpointReachability(edge, arm, WristCameraMount(), HomeSeed());
  EXPECT_FALSE(edge_report.all_reachable());
  EXPECT_LT(edge_report.unreachable.size(), 12u);
  for (int index : edge_report.unreachable) {
    EXPECT_FALSE(edge_report.views[index].reachable);
    EXPECT_FALSE(edge_report.views[index].joints.has_value());
    // Unreachable ones are on the far side of the object (camera further from the base).
    EXPECT_GT(edge[index].pose.position().head<2>().norm(), 0.6);
  }
}

}  // namespace
}  // namespace eta

namespace eta {
namespace {

// docs/method.md §4, groups in the object's frame: t1's image axis turns by -d when the object
// turns by +d, a half turn is the whole cycle of 4 groups of 45 deg, an unknown axis or another
// azimuth span keeps the world frame.
TEST(ObjectFrameGroups, AnObjectTurnedByASectorMovesItsGroupsByOne) {
  const ViewpointSettings s;  // 4 groups over azimuth 90-270 deg
  EXPECT_EQ(ObjectTurnSectors(0.0, s), 0);
  EXPECT_EQ(ObjectTurnSectors(-45.0, s), 1);   // object turned by +45 deg
  EXPECT_EQ(ObjectTurnSectors(40.0, s), -1);   // by -40 deg: the nearest whole sector
  EXPECT_EQ(ObjectTurnSectors(-20.0, s), 0);   // less than half a sector
  EXPECT_EQ(ObjectTurnSectors(-170.0, s), 0);  // the same axis as +10 deg
  EXPECT_EQ(ObjectTurnSectors(std::nan(""), s), 0);
  // A group seen at axis a is the same side of the object as the turned group at axis b.
  const int object_group = ToObjectFrameGroup(1, 10.0, s);
  EXPECT_EQ(object_group, 1);
  EXPECT_EQ(ToWorldGroup(object_group, -35.0, s), 2);   // turned by +45: one sector on
  EXPECT_EQ(ToWorldGroup(object_group, -125.0, s), 0);  // by +135 (= -45): wraps round
  EXPECT_EQ(ToWorldGroup(3, -45.0, s), 0);
  EXPECT_EQ(ToObjectFrameGroup(0, -45.0, s), 3);
  for (int g = 0; g < 4; ++g)
    for (double axis : {-80.0, -30.0, 0.0, 55.0, 89.0})
      EXPECT_EQ(ToWorldGroup(ToObjectFrameGroup(g, axis, s), axis, s), g);
  ViewpointSettings full = s;
  full.azimuth_min_deg = 0.0;
  full.azimuth_max_deg = 360.0;
  EXPECT_EQ(ObjectTurnSectors(-45.0, full), 0);
  EXPECT_EQ(ToWorldGroup(2, -45.0, full), 2);
}

}  // namespace
}  // namespace eta
