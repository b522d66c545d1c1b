#include "engine/kinematics/arm.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "engine/core/error.hpp"

namespace eta {
namespace {

constexpr double kPi = std::numbers::pi;

double RotationError(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle();
}
double PositionError(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return (a.translation() - b.translation()).norm();
}
bool SameModTwoPi(const JointVector& a, const JointVector& b, double tol) {
  for (int j = 0; j < 6; ++j) {
    if (std::abs(WrapToPi(a[j] - b[j])) > tol) return false;
  }
  return true;
}
JointVector RandomJoints(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> angle(-kPi, kPi);
  JointVector q;
  for (int j = 0; j < 6; ++j) q[j] = angle(rng);
  return q;
}

TEST(ArmKinematics, ZeroConfigurationMatchesPublishedGeometry) {
  const ArmKinematics arm;
  const Eigen::Isometry3d flange = arm.FlangeInBase(JointVector::Zero());
  // Stretched out along -x, shoulder + wrist offsets along -y, wrist 2 hangs d5 below d1.
  EXPECT_NEAR(flange.translation().x(), -0.425 - 0.3922, 1e-12);
  EXPECT_NEAR(flange.translation().y(), -(0.1333 + 0.0996), 1e-12);
  EXPECT_NEAR(flange.translation().z(), 0.1625 - 0.0997, 1e-12);
}

TEST(ArmKinematics, RandomRoundTripsFindEveryBranchAndTheOriginal) {
  const ArmKinematics arm;
  std::mt19937_64 rng(11);
  int total_solutions = 0, eight = 0;
  constexpr int kPoses = 5000;
  for (int i = 0; i < kPoses; ++i) {
    const JointVector q = RandomJoints(rng);
    const Eigen::Isometry3d target = arm.FlangeInBase(q);
    const std::vector<JointVector> solutions = arm.SolveFlangeInBase(target);
    ASSERT_FALSE(solutions.empty()) << "pose " << i;
    bool found_original = false;
    for (const JointVector& s : solutions) {
      const Eigen::Isometry3d back = arm.FlangeInBase(s);
      EXPECT_LT(PositionError(back, target), 1e-6);
      EXPECT_LT(RotationError(back, target), 1e-6);
      found_original = found_original || SameModTwoPi(s, q, 1e-6);
    }
    EXPECT_TRUE(found_original) << "pose " << i << " q = " << q.transpose();
    EXPECT_LE(solutions.size(), 8u);
    total_solutions += static_cast<int>(solutions.size());
    eight += solutions.size() == 8 ? 1 : 0;
  }
  // Most poses of a UR arm have 8 inverse solutions; for the rest the flipped shoulder or wrist
  // puts the planar 3R sub-problem out of reach (measured: 75 % have 8, average ~7.3).
  EXPECT_GT(eight, kPoses * 7 / 10);
  EXPECT_GT(total_solutions, kPoses * 7);
}

TEST(ArmKinematics, WorldBaseAndToolOffsetRoundTrip) {
  ArmKinematics arm;
  Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
  base.translate(Eigen::Vector3d(0.3, -0.2, 0.75));
  base.rotate(Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()));
  Eigen::Isometry3d tool = Eigen::Isometry3d::Identity();
  tool.translate(Eigen::Vector3d(0.0, 0.0, 0.16));  // e.g. a Robotiq 2F-85 TCP
  tool.rotate(Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitZ()));
  arm.set_base_to_world(base);
  arm.set_flange_to_tcp(tool);
  std::mt19937_64 rng(5);
  for (int i = 0; i < 2000; ++i) {
    const JointVector q = RandomJoints(rng);
    const Eigen::Isometry3d tcp = arm.Forward(q);
    EXPECT_LT(PositionError(tcp, base * arm.FlangeInBase(q) * tool), 1e-12);
    const auto nearest = arm.SolveNearest(tcp, q);
    ASSERT_TRUE(nearest.has_value());
    EXPECT_LT((*nearest - q).cwiseAbs().maxCoeff(), 1e-6) << "seeded with the answer";
    for (const JointVector& s : arm.Solve(tcp)) {
      EXPECT_TRUE(arm.limits().Contains(s));
      EXPECT_LT(PositionError(arm.Forward(s), tcp), 1e-6);
      EXPECT_LT(RotationError(arm.Forward(s), tcp), 1e-6);
    }
  }
}

TEST(ArmKinematics, WristSingularityStillSolves) {
  const ArmKinematics arm;
  // q5 = 0 makes joints 4 and 6 coaxial; tiny q5 values are numerically close to that.
  for (double q5 : {0.0, 1e-12, 1e-9, 1e-6, -1e-7, kPi}) {
    JointVector q;
    q << 0.3, -1.2, 1.4, -0.5, q5, 0.8;
    const Eigen::Isometry3d target = arm.FlangeInBase(q);
    const auto solutions = arm.SolveFlangeInBase(target);
    ASSERT_FALSE(solutions.empty()) << "q5 = " << q5;
    for (const JointVector& s : solutions) {
      EXPECT_LT(PositionError(arm.FlangeInBase(s), target), 1e-6) << "q5 = " << q5;
      EXPECT_LT(RotationError(arm.FlangeInBase(s), target), 1e-6) << "q5 = " << q5;
    }
  }
}

TEST(ArmKinematics, UnreachablePosesHaveNoSolution) {
  const ArmKinematics arm;
  Eigen::Isometry3d far = Eigen::Isometry3d::Identity();
  far.translation() = Eigen::Vector3d(1.5, 0.0, 0.3);  // beyond a2 + a3 + wrist offsets
  EXPECT_TRUE(arm.SolveFlangeInBase(far).empty());
  EXPECT_FALSE(arm.Reachable(far));
  Eigen::Isometry3d high = Eigen::Isometry3d::Identity();
  high.translation() = Eigen::Vector3d(0.0, 0.0, 1.3);
  EXPECT_TRUE(arm.Solve(high).empty());
  // Wrist centre on the base axis: closer than the shoulder offset d4.
  Eigen::Isometry3d axis = Eigen::Isometry3d::Identity();
  axis.translation() = Eigen::Vector3d(0.0, 0.0, 0.4 + 0.0996);
  EXPECT_TRUE(arm.Solve(axis).empty());
  Eigen::Isometry3d nan_pose = Eigen::Isometry3d::Identity();
  nan_pose.translation().x() = std::nan("");
  EXPECT_TRUE(arm.Solve(nan_pose).empty());
}

TEST(ArmKinematics, JointLimitsFilterSolutions) {
  JointLimits tight = JointLimits::Ur5eDefault();
  tight.lower[1] = -kPi;  // shoulder lift: only "arm above the shoulder" configurations
  tight.upper[1] = 0.0;
  tight.lower[2] = 0.0;  // elbow one-sided
  tight.upper[2] = kPi;
  const ArmKinematics full;
  const ArmKinematics limited(DhParameters::Ur5e(), tight);
  std::mt19937_64 rng(7);
  int fewer = 0;
  for (int i = 0; i < 1000; ++i) {
    const JointVector q = RandomJoints(rng);
    const Eigen::Isometry3d target = full.FlangeInBase(q);
    const auto all = full.SolveFlange(target);
    const auto kept = limited.SolveFlange(target);
    EXPECT_LE(kept.size(), all.size());
    fewer += kept.size() < all.size() ? 1 : 0;
    for (const JointVector& s : kept) EXPECT_TRUE(tight.Contains(s)) << s.transpose();
    if (tight.Contains(q)) {
      const auto nearest = limited.SolveFlangeNearest(target, q);
      ASSERT_TRUE(nearest.has_value());
      EXPECT_LT((*nearest - q).cwiseAbs().maxCoeff(), 1e-6);
    }
  }
  EXPECT_GT(fewer, 500);
  // Default limits: every joint within +-2 pi, elbow within +-pi.
  for (const JointVector& s : full.Solve(full.Forward(JointVector::Constant(0.4)))) {
    EXPECT_LE(std::abs(s[2]), kPi + 1e-12);
  }
}

TEST(ArmKinematics, NearestUsesTwoPiRepresentativesWithinLimits) {
  const ArmKinematics arm;  // +-2 pi: joint 1 at 3 rad is also reachable as 3 - 2 pi
  JointVector q;
  q << 3.0, -1.0, 1.2, -1.5, 1.1, -2.5;
  const Eigen::Isometry3d target = arm.Forward(q);
  JointVector seed = q;
  seed[0] = -3.2;
  seed[5] = 3.9;
  const auto nearest = arm.SolveNearest(target, seed);
  ASSERT_TRUE(nearest.has_value());
  EXPECT_NEAR((*nearest)[0], 3.0 - 2 * kPi, 1e-6);
  EXPECT_NEAR((*nearest)[5], -2.5 + 2 * kPi, 1e-6);
  EXPECT_NEAR((*nearest)[1], -1.0, 1e-6);
}

TEST(ArmKinematics, RejectsNonUrGeometryAndBadLimits) {
  DhParameters dh = DhParameters::Ur5e();
  dh.a[0] = 0.1;
  EXPECT_THROW(ArmKinematics{dh}, Error);
  JointLimits bad = JointLimits::Ur5eDefault();
  bad.lower[3] = 1.0;
  bad.upper[3] = -1.0;
  EXPECT_THROW(ArmKinematics(DhParameters::Ur5e(), bad), Error);
  bad = JointLimits::Ur5eDefault();
  bad.upper[0] = std::nan("");
  ArmKinematics arm;
  EXPECT_THROW(arm.set_limits(bad), Error);
  EXPECT_THROW(arm.SolveNearest(Eigen::Isometry3d::Identity(), JointVector::Constant(NAN)), Error);
}

}  // namespace
}  // namespace eta
