// Embodied labels: an accepted grasp seen in one view labels another view where it is visible
// (same world grasp, occlusion-tested against that view's depth, on its mask), and the labels of a
// grasp that did not lift are dropped when confirmation is on.
#include "engine/adapt/embodied_labels.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "engine/adapt/adaptation.hpp"
#include "engine/geometry/camera.hpp"

namespace eta {
namespace {

constexpr double kPlaneZ = 0.05;  // the top face every view sees (a 5 cm tall object's top)

// A view of the plane z = kPlaneZ from `eye`, looking at the origin: depth is exact everywhere.
Frame PlaneView(const Eigen::Vector3d& eye, double depth_offset = 0.0) {
  Frame frame;
  frame.intrinsics = Intrinsics::D435();
  frame.pose = CameraPose::LookAt(eye, Eigen::Vector3d(0, 0, kPlaneZ), Eigen::Vector3d::UnitY());
  const Intrinsics& k = frame.intrinsics;
  frame.depth = cv::Mat(k.height, k.width, CV_32FC1, cv::Scalar(0.0f));
  const Eigen::Matrix3d r = frame.pose.camera_to_world.linear();
  const Eigen::Vector3d o = frame.pose.position();
  for (int v = 0; v < k.height; ++v) {
    for (int u = 0; u < k.width; ++u) {
      const Eigen::Vector3d ray = r * Eigen::Vector3d((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0);
      const double t = (kPlaneZ - o.z()) / ray.z();
      if (t > 0) frame.depth.at<float>(v, u) = static_cast<float>(t + depth_offset);
    }
  }
  frame.rgb = cv::Mat(k.height, k.width, CV_8UC3, cv::Scalar(90, 90, 90));
  return frame;
}

ImageGrasp LabelAt(const Frame& frame, const Eigen::Vector3d& world, double angle, double width) {
  const auto pixel = ProjectWorld(frame.intrinsics, frame.pose, world);
  ImageGrasp g;
  g.x = pixel->x();
  g.y = pixel->y();
  g.angle = angle;
  g.width = width;
  g.quality = 0.9;
  return g;
}

TEST(EmbodiedLabels, AGraspSeenFromAboveLandsOnTheSameWorldPointInAnObliqueView) {
  const Frame above = PlaneView({0.0, 0.0, 0.55});
  const Frame oblique = PlaneView({0.0, -0.30, 0.45});
  const Eigen::Vector3d point(0.02, 0.01, kPlaneZ);
  const ImageGrasp label = LabelAt(above, point, 0.0, 60.0);
  const auto projected = ProjectLabel(label, above, oblique, cv::Mat());
  ASSERT_TRUE(projected.has_value());
  const auto expected = ProjectWorld(oblique.intrinsics, oblique.pose, point);
  EXPECT_NEAR(projected->x, expected->x(), 0.5);
  EXPECT_NEAR(projected->y, expected->y(), 0.5);
  // The closing axis is the world x axis in both views; the oblique view sees it nearly horizontal
  // too, and farther away, so narrower.
  EXPECT_NEAR(projected->angle, 0.0, 0.05);
  EXPECT_LT(projected->width, label.width);
  EXPECT_GT(projected->width, 0.5 * label.width);
  // Into itself: the identity.
  const auto same = ProjectLabel(label, above, above, cv::Mat());
  ASSERT_TRUE(same.has_value());
  EXPECT_NEAR(same->x, label.x, 1e-6);
  EXPECT_NEAR(same->width, label.width, 1e-6);
}

TEST(EmbodiedLabels, OccludedOffTheMaskOrWithoutDepthLabelsNothing) {
  const Frame above = PlaneView({0.0, 0.0, 0.55});
  const Eigen::Vector3d point(0.0, 0.0, kPlaneZ);
  const ImageGrasp label = LabelAt(above, point, 0.4, 50.0);
  // Something 3 cm in front of the point in the other view: occluded.
  const Frame occluded = PlaneView({0.0, -0.30, 0.45}, -0.03);
  EXPECT_FALSE(ProjectLabel(label, above, occluded, cv::Mat()).has_value());
  // The other view's ray misses the point by 3 cm (it sees farther): not the same surface.
  const Frame beyond = PlaneView({0.0, -0.30, 0.45}, +0.03);
  EXPECT_FALSE(ProjectLabel(label, above, beyond, cv::Mat()).has_value());
  // Visible, but off the object's mask there.
  const Frame oblique = PlaneView({0.0, -0.30, 0.45});
  const cv::Mat empty_mask = cv::Mat::zeros(oblique.depth.size(), CV_8UC1);
  EXPECT_FALSE(ProjectLabel(label, above, oblique, empty_mask).has_value());
  const cv::Mat full_mask(oblique.depth.size(), CV_8UC1, cv::Scalar(255));
  EXPECT_TRUE(ProjectLabel(label, above, oblique, full_mask).has_value());
  // No depth reading under the label in its own view: nothing to lift.
  Frame holes = above;
  holes.depth = cv::Mat::zeros(above.depth.size(), CV_32FC1);
  EXPECT_FALSE(ProjectLabel(label, holes, oblique, cv::Mat()).has_value());
}

CandidateRecord Accepted(const ImageGrasp& grasp, double score) {
  CandidateRecord c;
  c.index = 0;
  c.grasp = grasp;
  c.score.valid = true;
  c.score.score = score;
  c.kept = true;
  return c;
}

std::vector<StepRecord> TwoViewsAndAGrasp(bool lifted) {
  std::vector<StepRecord> steps(3);
  steps[0].index = 0;
  steps[0].viewpoint = 0;
  steps[0].group = 0;
  steps[0].frame = PlaneView({0.0, -0.30, 0.45});
  steps[0].decision.action = ViewAction::kExplore;
  steps[0].decision.epsilon = 4.0;
  steps[1].index = 1;
  steps[1].viewpoint = 3;
  steps[1].group = 1;
  steps[1].frame = PlaneView({0.0, 0.0, 0.55});
  steps[1].decision.action = ViewAction::kGrasp;
  steps[1].decision.epsilon = 4.0;
  steps[1].decision.candidates = {
      Accepted(LabelAt(steps[1].frame, {0.01, 0.0, kPlaneZ}, 0.2, 50.0), 7.0)};
  steps[2].index = 2;
  steps[2].kind = StepKind::kGrasp;
  GraspOutcome outcome;
  outcome.attempted = true;
  outcome.success = lifted;
  steps[2].outcome = outcome;
  return steps;
}

TEST(EmbodiedLabels, ExploredViewsAddTheVisibleProjectionsConfirmationDropsAFailedGrasp) {
  AdaptSettings settings;
  settings.views = AdaptViews::kMulti;
  const auto steps = TwoViewsAndAGrasp(/*lifted=*/false);
  settings.label_views = LabelViews::kDecided;
  EXPECT_EQ(AdaptationViews(steps, {}, settings).size(), 1u);

  settings.label_views = LabelViews::kExplored;
  CapturedView t1;
  t1.frame = PlaneView({0.25, 0.0, 0.45});
  t1.viewpoint = 6;
  AdaptationViewCounts counts;
  const auto views = AdaptationViews(steps, {t1}, settings, &counts);
  ASSERT_EQ(views.size(), 3u);  // the grasp view, the explored view 0 and t1
  EXPECT_EQ(counts.projected_views, 2);
  EXPECT_EQ(views[1].step_index, 0);
  EXPECT_EQ(views[2].step_index, -1);  // t1, captured outside the loop's steps
  EXPECT_EQ(views[2].viewpoint, 6);
  for (const auto& v : views) EXPECT_EQ(v.labels.size(), 1u);

  // A t1 whose viewpoint a step already visited is not added twice.
  t1.viewpoint = 0;
  EXPECT_EQ(AdaptationViews(steps, {t1}, settings).size(), 2u);

  settings.confirm = AdaptConfirm::kLift;
  const auto dropped = AdaptationViews(steps, {}, settings, &counts);
  EXPECT_TRUE(dropped.empty());
  EXPECT_TRUE(counts.unconfirmed);
  EXPECT_EQ(AdaptationViews(TwoViewsAndAGrasp(/*lifted=*/true), {}, settings, &counts).size(), 2u);
  EXPECT_FALSE(counts.unconfirmed);
}

}  // namespace
}  // namespace eta
