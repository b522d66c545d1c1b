// The whole per-view assessment: constraints, primary criteria, score, decision and records.
#include "engine/assess/assessor.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>

#include "engine/core/error.hpp"
#include "engine/explore/viewpoints.hpp"

namespace eta {
namespace {

constexpr double kPi = std::numbers::pi;

// A flat scene at 0.5 m seen straight on (identity camera pose), a thin vertical bar as object
// (x 314..325, y 200..279: centroid (319.5, 239.5)), and a far patch beyond CL_max.
Frame BarFrame() {
  Frame f;
  f.depth = cv::Mat(480, 640, CV_32FC1, cv::Scalar(0.5f));
  f.depth(cv::Rect(500, 0, 140, 480)).setTo(2.0f);
  return f;
}
cv::Mat BarMask() {
  cv::Mat mask = cv::Mat::zeros(480, 640, CV_8UC1);
  mask(cv::Rect(314, 200, 12, 80)).setTo(255);
  return mask;
}
ImageGrasp Across(double x, double y, double width) { return {x, y, width, 0.0, 0.9, 0.0}; }
// The hand-computed figures below bound the full opening (docs/method.md §5, the opening rule).
AssessSettings OpeningRuleSettings() {
  AssessSettings settings;
  settings.embodied.width_rule = WidthRule::kOpening;
  return settings;
}

TEST(GraspAssessor, EveryCriterionAndTheDecision) {
  // Reachable unless the TCP is more than 2 cm below the optical axis.
  auto reach = std::make_shared<FunctionReachability>(
      [](const Eigen::Isometry3d& tcp) { return tcp.translation().y() <= 0.02; }, "test-zone");
  // Along the camera axis, so the TCP is the de-projected point (the planar default is tested in
  // UrArmIkDecidesReachability and tests/engine/grasp/execution_test.cpp).
  AssessSettings settings = OpeningRuleSettings();
  settings.embodied.grasp_approach = GraspApproach::kCamera;
  GraspAssessor assessor(settings, reach);
  const std::vector<ImageGrasp> candidates = {
      Across(319.5, 249.5, 20),           // 0: good: 20 px at 0.5 m = 16.3 mm, d = 10 px
      Across(319.5, 239.5, 60),           // 1: 48.8 mm > W_max / 4
      Across(560, 240, 20),               // 2: depth 2.0 m > CL_max (and off the mask)
      Across(400, 240, 20),               // 3: centre off the mask
      {319.5, 240, 20, kPi / 2, 0.9, 0},  // 4: closing along the bar: corners on the object
      Across(319.5, 270, 20),             // 5: TCP y = 30.5 px * 0.5 / 615 = 24.8 mm: unreachable
      Across(319.5, 229.5, 18),           // 6: good too, d = 10, w = 18 -> higher S than 0
  };
  const ViewDecision d = assessor.Assess(BarFrame(), candidates, BarMask());
  ASSERT_EQ(d.candidates.size(), candidates.size());
  EXPECT_NEAR(d.hull.centroid.x(), 319.5, 1e-9);
  EXPECT_NEAR(d.hull.centroid.y(), 239.5, 1e-9);

  const CandidateRecord& good = d.candidates[0];
  EXPECT_TRUE(good.kept) << good.drop_reason;
  EXPECT_EQ(good.depth.verdict, Verdict::kPass);
  EXPECT_NEAR(good.depth.value, 0.5, 1e-7);
  EXPECT_NEAR(good.width.value, 20 * 0.5 / 615.0, 1e-7);
  EXPECT_EQ(good.reachable.verdict, Verdict::kPass);
  EXPECT_EQ(good.centre_on_mask.verdict, Verdict::kPass);
  EXPECT_EQ(good.corners_off_hull.verdict, Verdict::kPass);
  EXPECT_NEAR(good.score.centroid_distance_px, 10.0, 1e-9);
  EXPECT_NEAR(good.score.centre_term, 9.0, 1e-9);
  EXPECT_NEAR(good.score.width_term, 6.1, 1e-9);
  EXPECT_NEAR(good.score.score, 15.1, 1e-9);
  EXPECT_TRUE(good.drop_reason.empty());
  ASSERT_TRUE(good.tcp_in_world.has_value());
  // The de-projected point, the finger depth further along the optical axis.
  EXPECT_NEAR(good.tcp_in_world->translation().z(), 0.5 + GraspMotion{}.insertion_m, 1e-7);

  EXPECT_FALSE(d.candidates[1].kept);
  EXPECT_EQ(d.candidates[1].width.verdict, Verdict::kFail);
  EXPECT_EQ(d.candidates[1].drop_reason.rfind("width:", 0), 0u) << d.candidates[1].drop_reason;
  EXPECT_EQ(d.candidates[2].drop_reason.rfind("depth:", 0), 0u) << d.candidates[2].drop_reason;
  EXPECT_NEAR(d.candidates[2].depth.value, 2.0, 1e-7);
  EXPECT_EQ(d.candidates[3].drop_reason, "centre: centre off the object mask");
  EXPECT_TRUE(d.candidates[3].constraints_passed);
  EXPECT_EQ(d.candidates[4].corners_off_hull.value, 4.0);
  EXPECT_EQ(d.candidates[4].drop_reason.rfind("corners:", 0), 0u);
  EXPECT_EQ(d.candidates[5].reachable.verdict, Verdict::kFail);
  EXPECT_EQ(d.candidates[5].drop_reason.rfind("reachability:", 0), 0u);
  EXPECT_TRUE(d.candidates[5].primary_passed);  // still evaluated and recorded

  const CandidateRecord& better = d.candidates[6];
  EXPECT_TRUE(better.kept) << better.drop_reason;
  EXPECT_NEAR(better.score.score, 9.0 + 122.0 / 18.0, 1e-9);
  EXPECT_EQ(d.action, ViewAction::kGrasp);
  EXPECT_EQ(d.best, 6);
  EXPECT_NEAR(d.best_score, 9.0 + 122.0 / 18.0, 1e-9);
  EXPECT_NE(d.reason.find(">= epsilon"), std::string::npos);
  EXPECT_EQ(d.best_candidate(), &d.candidates[6]);
}

TEST(GraspAssessor, ExploresWhenTheBestScoreIsBelowEpsilon) {
  // 2F-140 (widths up to 35 mm = 43 px at 0.5 m): a kept candidate far from the centroid.
  AssessSettings settings = OpeningRuleSettings();
  settings.embodied.gripper_max_opening_m = 0.140;
  GraspAssessor assessor(settings);
  cv::Mat long_bar = cv::Mat::zeros(480, 640, CV_8UC1);
  long_bar(cv::Rect(314, 100, 12, 280)).setTo(255);  // centroid (319.5, 239.5)
  const ViewDecision d = assessor.Assess(BarFrame(), {Across(319.5, 339.5, 40)}, long_bar);
  ASSERT_TRUE(d.candidates[0].kept) << d.candidates[0].drop_reason;
  EXPECT_NEAR(d.candidates[0].score.score, 90.0 / 100.0 + 122.0 / 40.0, 1e-9);  // 3.95
  EXPECT_EQ(d.action, ViewAction::kExplore);
  EXPECT_EQ(d.best, 0);
  EXPECT_NE(d.reason.find("< epsilon"), std::string::npos);
  // The same view passes with epsilon 3 (the paper's ablation range 3..5).
  settings.quality.epsilon = 3.0;
  EXPECT_EQ(GraspAssessor(settings).Assess(BarFrame(), {Across(319.5, 339.5, 40)}, long_bar).action,
            ViewAction::kGrasp);
}

TEST(GraspAssessor, EmptyMaskNeverCrashes) {
  GraspAssessor assessor(OpeningRuleSettings());
  for (const cv::Mat& mask : {cv::Mat(cv::Mat::zeros(480, 640, CV_8UC1)), cv::Mat()}) {
    const ViewDecision d = assessor.Assess(BarFrame(), {Across(320, 240, 20)}, mask);
    EXPECT_TRUE(d.hull.empty());
    EXPECT_EQ(d.action, ViewAction::kExplore);
    EXPECT_EQ(d.reason, "empty mask: no object segmented");
    const CandidateRecord& r = d.candidates[0];
    EXPECT_TRUE(r.constraints_passed);
    EXPECT_EQ(r.centre_on_mask.detail, "empty mask");
    EXPECT_EQ(r.corners_off_hull.detail, "empty mask");
    EXPECT_EQ(r.score.reason, "empty mask");
    EXPECT_EQ(r.drop_reason, "centre: empty mask");
    EXPECT_FALSE(r.kept);
  }
}

TEST(GraspAssessor, NanDepthAtTheCentre) {
  Frame frame = BarFrame();
  frame.depth.at<float>(250, 320) = std::numeric_limits<float>::quiet_NaN();
  const ImageGrasp g = Across(320, 250, 20);
  const ViewDecision d = GraspAssessor().Assess(frame, {g}, BarMask());
  const CandidateRecord& r = d.candidates[0];
  EXPECT_EQ(r.depth.verdict, Verdict::kFail);
  EXPECT_EQ(r.drop_reason, "depth: no depth reading at centre");
  EXPECT_EQ(r.width.verdict, Verdict::kFail);  // no metric width without depth
  EXPECT_FALSE(r.camera_grasp.has_value());
  EXPECT_EQ(r.centre_on_mask.verdict, Verdict::kPass);  // the rest is still recorded
  EXPECT_TRUE(r.score.valid);
  EXPECT_EQ(d.action, ViewAction::kExplore);
  // A median window bridges the hole.
  AssessSettings windowed = OpeningRuleSettings();
  windowed.quality.depth_window_px = 2;
  EXPECT_TRUE(GraspAssessor(windowed).Assess(frame, {g}, BarMask()).candidates[0].kept);
}

TEST(GraspAssessor, BadCandidatesAreRecordedNotThrown) {
  const std::vector<ImageGrasp> bad = {{NAN, 240, 20, 0, 1, 0},
                                       {320, 240, 0, 0, 1, 0},
                                       {320, 240, -5, 0, 1, 0},
                                       {320, 240, NAN, 0, 1, 0}};
  const ViewDecision d = GraspAssessor().Assess(BarFrame(), bad, BarMask());
  for (const CandidateRecord& r : d.candidates) {
    EXPECT_FALSE(r.kept);
    EXPECT_FALSE(r.drop_reason.empty());
  }
  EXPECT_NE(d.candidates[0].drop_reason.find("non-finite"), std::string::npos);
  EXPECT_NE(d.candidates[1].drop_reason.find("width"), std::string::npos);
  EXPECT_EQ(d.reason, "every candidate was dropped");
  EXPECT_EQ(GraspAssessor().Assess(BarFrame(), {}, BarMask()).reason, "no grasp candidates");
}

TEST(GraspAssessor, InverseKinematicsOnlyForCandidatesThatPassEverythingElse) {
  int solved = 0;
  auto counting = std::make_shared<FunctionReachability>(
      [&](const Eigen::Isometry3d&) {
        ++solved;
        return true;
      },
      "counting");
  const ViewDecision d =
      GraspAssessor(OpeningRuleSettings(), counting)
          .Assess(BarFrame(), {Across(319.5, 249.5, 20), Across(400, 240, 20)}, BarMask());
  EXPECT_EQ(solved, 3);  // the first's pre-grasp, grasp and lift; the second is off the mask
  EXPECT_EQ(d.candidates[1].reachable.verdict, Verdict::kSkipped);
  EXPECT_EQ(d.candidates[1].drop_reason, "centre: centre off the object mask");
}

TEST(GraspAssessor, ReachabilitySkippedWithoutAModelOrWhenDisabled) {
  const ViewDecision d = GraspAssessor(OpeningRuleSettings())
                             .Assess(BarFrame(), {Across(319.5, 249.5, 20)}, BarMask());
  EXPECT_EQ(d.candidates[0].reachable.verdict, Verdict::kSkipped);
  EXPECT_EQ(d.candidates[0].reachable.detail, "no reachability model");
  EXPECT_TRUE(d.candidates[0].kept);
  AssessSettings off = OpeningRuleSettings();
  off.embodied.check_reachability = false;
  auto never = std::make_shared<FunctionReachability>([](const auto&) { return false; }, "never");
  const ViewDecision skipped =
      GraspAssessor(off, never).Assess(BarFrame(), {Across(319.5, 249.5, 20)}, BarMask());
  EXPECT_EQ(skipped.candidates[0].reachable.verdict, Verdict::kSkipped);
  EXPECT_TRUE(skipped.candidates[0].kept);
}

TEST(GraspAssessor, UrArmIkDecidesReachability) {
  // The camera at the first default viewpoint above an object 55 cm in front of a UR5e; a grasp
  // at the image centre is on the object. Moving the arm 3 m away makes it unreachable.
  const Eigen::Vector3d object(0.55, 0.0, 0.03);
  const Viewpoint view = MakeViewpoints(ViewpointSettings{}, object)[0];
  Frame frame = BarFrame();
  frame.depth.setTo(0.4f);
  frame.pose = view.pose;
  ArmKinematics arm;
  Eigen::Isometry3d gripper = Eigen::Isometry3d::Identity();
  gripper.translation().z() = 0.16;  // Robotiq 2F-85 TCP
  arm.set_flange_to_tcp(gripper);
  const ImageGrasp g = Across(319.5, 239.5, 20);
  const auto reach = std::make_shared<IkReachability>(arm);
  const ViewDecision near =
      GraspAssessor(OpeningRuleSettings(), reach).Assess(frame, {g}, BarMask());
  EXPECT_EQ(near.candidates[0].reachable.verdict, Verdict::kPass);
  ASSERT_TRUE(near.candidates[0].tcp_in_world.has_value());
  // Planar execution: the TCP goes the default 15 mm finger depth below the seen surface.
  EXPECT_LT((near.candidates[0].tcp_in_world->translation() - object +
             Eigen::Vector3d(0, 0, GraspMotion{}.insertion_m))
                .norm(),
            0.01);
  EXPECT_NEAR(near.candidates[0].tcp_in_world->linear().col(2).z(), -1.0, 1e-12);
  Eigen::Isometry3d far_base = Eigen::Isometry3d::Identity();
  far_base.translation() = Eigen::Vector3d(-3.0, 0.0, 0.0);
  arm.set_base_to_world(far_base);
  const ViewDecision far =
      GraspAssessor(OpeningRuleSettings(), std::make_shared<IkReachability>(arm))
          .Assess(frame, {g}, BarMask());
  EXPECT_EQ(far.candidates[0].reachable.verdict, Verdict::kFail);
  EXPECT_EQ(far.action, ViewAction::kExplore);
}

TEST(GraspAssessor, CameraApproachTcpPoseFollowsTheCameraGrasp) {
  CameraPose camera = CameraPose::LookAt({0.3, 0.1, 0.5}, {0.5, 0.0, 0.0});
  const auto cg = ToCameraGrasp({400, 200, 30, 0.6, 1, 0}, 0.45, Intrinsics::D435());
  ASSERT_TRUE(cg.has_value());
  GraspMotion motion;
  motion.insertion_m = 0.01;
  motion.table_height_m = -1.0;  // no table in the way
  const WorldGrasp world = ExecutableGrasp(*cg, camera, GraspApproach::kCamera, 0.085);
  const Eigen::Isometry3d tcp = PlanGraspPoses(world, motion).grasp;
  const Eigen::Matrix3d r = tcp.linear();
  EXPECT_NEAR((r.transpose() * r - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-12);
  EXPECT_NEAR(r.determinant(), 1.0, 1e-12);
  EXPECT_NEAR((r.col(2) - camera.optical_axis()).norm(), 0.0, 1e-12);  // approach
  EXPECT_NEAR((r.col(0) - camera.camera_to_world.linear() * cg->closing_axis).norm(), 0.0, 1e-12);
  EXPECT_NEAR(
      (tcp.translation() - camera.camera_to_world * (cg->centre + 0.01 * Eigen::Vector3d::UnitZ()))
          .norm(),
      0.0, 1e-12);
}

TEST(GraspAssessor, JsonRecordsEveryCriterion) {
  auto reach = std::make_shared<FunctionReachability>([](const auto&) { return true; }, "all");
  const ViewDecision d =
      GraspAssessor(OpeningRuleSettings(), reach)
          .Assess(BarFrame(), {Across(319.5, 249.5, 20), Across(560, 240, 20)}, BarMask());
  const nlohmann::json j = nlohmann::json::parse(ToJson(d).dump());
  EXPECT_EQ(j.at("action"), "grasp");
  EXPECT_EQ(j.at("best"), 0);
  EXPECT_EQ(j.at("epsilon"), 4.0);
  EXPECT_EQ(j.at("hull").at("polygon").size(), 4u);
  EXPECT_NEAR(j.at("hull").at("centroid")[0].get<double>(), 319.5, 1e-9);
  const auto& c0 = j.at("candidates")[0];
  for (const char* key : {"depth", "width", "reachable", "centre_on_mask", "corners_off_hull"}) {
    EXPECT_EQ(c0.at(key).at("verdict"), "pass") << key;
  }
  EXPECT_NEAR(c0.at("score").at("S").get<double>(), 15.1, 1e-9);
  EXPECT_NEAR(c0.at("score").at("centre_term").get<double>(), 9.0, 1e-9);
  EXPECT_EQ(c0.at("corners").size(), 4u);
  EXPECT_TRUE(c0.contains("tcp_in_world"));
  const auto& c1 = j.at("candidates")[1];
  EXPECT_EQ(c1.at("depth").at("verdict"), "fail");
  EXPECT_FALSE(c1.at("kept").get<bool>());
  EXPECT_EQ(c1.at("drop_reason").get<std::string>().rfind("depth:", 0), 0u);
  // An empty mask writes a null centroid and null scores, not NaN.
  const nlohmann::json empty =
      ToJson(GraspAssessor().Assess(BarFrame(), {Across(320, 240, 20)}, cv::Mat()));
  EXPECT_TRUE(empty.at("hull").at("centroid").is_null());
  EXPECT_TRUE(empty.at("candidates")[0].at("score").at("S").is_null());
  EXPECT_TRUE(empty.at("best_score").is_null());
}

TEST(GraspAssessor, MalformedFramesAndMasksThrow) {
  GraspAssessor assessor(OpeningRuleSettings());
  EXPECT_THROW(assessor.Assess(Frame{}, {}, cv::Mat()), Error);
  EXPECT_THROW(assessor.Assess(BarFrame(), {}, cv::Mat::zeros(240, 320, CV_8UC1)), Error);
  EXPECT_THROW(assessor.Assess(BarFrame(), {}, cv::Mat::zeros(480, 640, CV_32FC1)), Error);
  AssessSettings bad;
  bad.quality.lambda1 = std::nan("");
  EXPECT_THROW(GraspAssessor{bad}, Error);
}

TEST(GraspAssessor, WidthRulesBoundTheirOwnQuantityAndScoreIt) {
  // 30 px at 0.5 m (fx 615) = 24.4 mm opening: too wide for the opening rule (W_max/4 = 21.25 mm),
  // a 12.2 mm half-opening within [8.5, 21.25] mm for ggcnn, inside [5, 85] mm for gripper.
  const std::vector<ImageGrasp> wide = {Across(319.5, 249.5, 30)};
  AssessSettings settings;
  for (WidthRule rule : {WidthRule::kGgcnn, WidthRule::kOpening, WidthRule::kGripper}) {
    settings.embodied.width_rule = rule;
    const CandidateRecord r =
        GraspAssessor(settings).Assess(BarFrame(), wide, BarMask()).candidates[0];
    SCOPED_TRACE(ToString(rule));
    EXPECT_EQ(r.width.verdict, rule == WidthRule::kOpening ? Verdict::kFail : Verdict::kPass);
    EXPECT_NE(r.width.detail.find(ToString(rule)), std::string::npos) << r.width.detail;
    const double quantity_px = rule == WidthRule::kGgcnn ? 15.0 : 30.0;
    EXPECT_NEAR(r.width.value, quantity_px * 0.5 / 615.0, 1e-7);
    EXPECT_NEAR(r.score.width_term, 122.0 / quantity_px, 1e-9);
  }
  EXPECT_EQ(AssessSettings{}.embodied.width_rule, WidthRule::kGgcnn);  // the default
  EXPECT_EQ(ParseWidthRule("gripper"), WidthRule::kGripper);
  EXPECT_THROW(ParseWidthRule("half"), Error);
}

}  // namespace
}  // namespace eta
