// In a small seeded scene, adapting GNet on pseudo-labels of a few views of one object raises its
// accuracy (rectangle metric) on held-out views of the same object. The pseudo-labels are what
// the assessor accepts among the simulator's physics-checked grasps projected into the training
// views (a stand-in for a detector good enough to propose them); the held-out views are never
// trained on.
#include <gtest/gtest.h>

#include "engine/adapt/adaptation.hpp"
#include "engine/assess/assessor.hpp"
#include "engine/assess/reachability.hpp"
#include "engine/eval/rectangle_metric.hpp"
#include "engine/explore/viewpoints.hpp"
#include "engine/gnet/detector.hpp"
#include "engine/perception/instance_segmenter.hpp"
#include "sim/gl/context.hpp"
#include "sim/scenario/scenario.hpp"
#include "sim/truth/antipodal.hpp"

namespace eta {
namespace {

struct View {
  Frame frame;
  cv::Mat mask;
  std::vector<GraspRectangle> truth;
};

TEST(AdaptationHeldOut, AdaptingOnSomeViewsRaisesAccuracyOnOtherViews) {
  auto context = sim::CreateHeadlessContext();
  const auto catalogue = sim::ObjectCatalogue::Load(sim::DefaultCataloguePath());
  sim::MeshLibrary meshes;
  sim::ScenarioSettings settings;
  settings.object = "box";
  settings.seed = 3;
  sim::Scenario scenario(catalogue, meshes, settings);
  const auto& object = scenario.scene().object(scenario.object_id());
  const Eigen::Isometry3d pose = scenario.scene().ObjectPose(scenario.object_id());
  sim::AntipodalSettings antipodal;
  antipodal.seed = 3;
  antipodal.friction = 1.2 * object.spec.friction;
  const auto truth = sim::CheckGraspsInPhysics(
      sim::SampleAntipodalGrasps(*object.spec.mesh, pose, antipodal), object.spec, pose,
      scenario.scene().table(), sim::SimRobotSettings{}, 16, 10);
  ASSERT_FALSE(truth.empty());

  InstanceMaskSegmenter segmenter(static_cast<int32_t>(scenario.object_id()));
  std::vector<View> views;
  for (const auto& vp : MakeViewpoints(ViewpointSettings{}, scenario.ObjectCentre())) {
    if (!scenario.robot().MoveCameraTo(vp.pose).ok) continue;
    View v;
    v.frame = scenario.robot().camera().Capture();
    v.mask = segmenter.Segment(v.frame);
    v.truth = sim::ProjectTruthGrasps(truth, v.frame.intrinsics, v.frame.pose);
    views.push_back(std::move(v));
  }
  ASSERT_GE(views.size(), 8u);

  // Training views: every third one; the others are held out.
  AssessSettings assess;
  assess.embodied.gripper_max_opening_m = scenario.robot().max_opening_m();
  GraspAssessor assessor(assess, std::make_shared<IkReachability>(scenario.robot().arm()));
  std::vector<PseudoLabelView> labelled;
  std::vector<const View*> held_out;
  for (size_t i = 0; i < views.size(); ++i) {
    if (i % 3 != 0) {
      held_out.push_back(&views[i]);
      continue;
    }
    std::vector<ImageGrasp> proposals;
    for (const auto& r : views[i].truth) proposals.push_back(FromRectangle(r));
    PseudoLabelView p;
    p.depth = views[i].frame.depth;
    p.rgb = views[i].frame.rgb;
    p.crop_origin = CentredCropOrigin(p.depth.size());
    p.labels = AcceptedCandidates(assessor.Assess(views[i].frame, proposals, views[i].mask));
    if (!p.labels.empty()) labelled.push_back(std::move(p));
  }
  ASSERT_GE(labelled.size(), 2u) << "the assessor accepted too few ground-truth grasps";

  GraspDetector detector(GraspNetwork::Create(GnetArchitecture::kGgcnn, 1, 21));
  auto accuracy = [&] {
    int correct = 0;
    for (const View* v : held_out) {
      const auto top = detector.Predict(v->frame.depth, std::nullopt, v->frame.rgb, 1);
      correct += !top.empty() && MatchGrasp(top.front(), v->truth).correct;
    }
    return static_cast<double>(correct) / held_out.size();
  };
  const double before = accuracy();
  AdaptSettings adapt;
  adapt.steps = 40;
  adapt.learning_rate = 1e-3;
  const AdaptReport report =
      AdaptGnet(detector.network(), MakePseudoLabelSamples(labelled, 1), {}, adapt);
  ASSERT_TRUE(report.attempted);
  EXPECT_FALSE(report.rolled_back) << report.note;
  EXPECT_LT(report.loss_after, report.loss_before);
  const double after = accuracy();
  std::printf("held-out accuracy %.2f -> %.2f over %zu views (%zu training views)\n", before, after,
              held_out.size(), labelled.size());
  EXPECT_GT(after, before);
}

}  // namespace
}  // namespace eta
