#include "sim/truth/antipodal.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "sim/assets/primitives.hpp"
#include "sim/gl/context.hpp"
#include "sim/scenario/scenario.hpp"

namespace eta::sim {
namespace {

TEST(Antipodal, BoxGivesGraspsAcrossItsFaces) {
  const TriangleMesh box = MakeBox(Eigen::Vector3f(0.02f, 0.03f, 0.025f));
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation().z() = 0.025;
  AntipodalSettings settings;
  const auto grasps = SampleAntipodalGrasps(box, pose, settings);
  ASSERT_FALSE(grasps.empty());
  int across_x = 0, across_y = 0;
  for (const auto& g : grasps) {
    EXPECT_NEAR(g.quality, 1.0, 1e-9);  // box faces are exactly antipodal
    EXPECT_NEAR(g.approach.dot(g.closing_axis), 0.0, 1e-9);
    EXPECT_LT(g.approach.z(), -0.99);  // straight down for horizontal closing axes
    if (std::abs(g.closing_axis.x()) > 0.99) {
      EXPECT_NEAR(g.width_m, 0.04, 1e-6);
      ++across_x;
    }
    if (std::abs(g.closing_axis.y()) > 0.99) {
      EXPECT_NEAR(g.width_m, 0.06, 1e-6);
      ++across_y;
    }
    EXPECT_GE(g.centre.z(), settings.min_centre_height_m);
  }
  EXPECT_GT(across_x, 3);
  EXPECT_GT(across_y, 3);
  // Vertical closing (top-bottom, 5 cm) is never a top grasp.
  for (const auto& g : grasps) EXPECT_LT(std::abs(g.closing_axis.z()), 0.5);
}

TEST(Antipodal, SamplingIsDeterministicPerSeed) {
  const TriangleMesh box = MakeBox(Eigen::Vector3f(0.02f, 0.03f, 0.025f));
  AntipodalSettings settings;
  settings.seed = 4;
  const auto a = SampleAntipodalGrasps(box, Eigen::Isometry3d::Identity(), settings);
  const auto b = SampleAntipodalGrasps(box, Eigen::Isometry3d::Identity(), settings);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i].centre, b[i].centre);
}

TEST(Antipodal, PhysicsKeepsOnlyGraspsThatHold) {
  auto box = std::make_shared<TriangleMesh>(MakeBox(Eigen::Vector3f(0.02f, 0.03f, 0.025f)));
  ObjectSpec spec{"box", "box", box, {0.8f, 0.2f, 0.2f}, 0.08, 0.9, nullptr};
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation().z() = 0.025;
  const auto candidates = SampleAntipodalGrasps(*box, pose, AntipodalSettings{});
  PhysicsCheckTally tally;
  const auto held = CheckGraspsInPhysics(candidates, spec, pose, TableSettings{},
                                         SimRobotSettings{}, 8, 4, &tally);
  ASSERT_FALSE(held.empty());
  for (const auto& g : held) {
    EXPECT_TRUE(g.checked);
    EXPECT_TRUE(g.held);
  }
  // The tally accounts for every executed candidate: held ones and each failure with its reason.
  EXPECT_EQ(tally.held, static_cast<int>(held.size()));
  int failed = 0;
  for (const auto& [message, count] : tally.failures) {
    EXPECT_FALSE(message.empty());
    failed += count;
  }
  EXPECT_EQ(tally.held + failed, tally.checked);
  EXPECT_LE(tally.checked, 8);
  PhysicsCheckTally sum;
  sum.Add(tally);
  sum.Add(tally);
  EXPECT_EQ(sum.checked, 2 * tally.checked);
  EXPECT_EQ(sum.held, 2 * tally.held);
}

struct CheckCounts {
  int checked = 0;
  int held = 0;
};

// Executes the best `count` candidates on `mesh` resting upright with its centre `rest_height_m`
// above the table.
CheckCounts CheckBest(TriangleMesh mesh, double rest_height_m, double mass_kg, int count) {
  auto shared = std::make_shared<TriangleMesh>(std::move(mesh));
  ObjectSpec spec{"object", "test", shared, {0.8f, 0.8f, 0.8f}, mass_kg, 0.6, nullptr};
  const Eigen::Isometry3d pose(Eigen::Translation3d(0.0, 0.0, rest_height_m));
  const auto candidates = SampleAntipodalGrasps(*shared, pose, AntipodalSettings{});
  PhysicsCheckTally tally;
  const auto held = CheckGraspsInPhysics(candidates, spec, pose, TableSettings{},
                                         SimRobotSettings{}, count, count, &tally);
  return {tally.checked, static_cast<int>(held.size())};
}

TEST(Antipodal, WellAlignedGraspsOfAnEggHold) {
  // 58 x 44 mm egg lying down, 59 g. Bullet's default contact path let the fingers sink into the
  // hull without contact and squirt the egg out (0 of the best 6 held); the separating-axis path
  // and a stall test that tolerates finger chatter hold all of them.
  const CheckCounts counts =
      CheckBest(MakeEllipsoid(Eigen::Vector3f(0.029f, 0.022f, 0.022f), 32, 16), 0.022, 0.059, 6);
  EXPECT_EQ(counts.checked, 6);
  EXPECT_EQ(counts.held, 6);
}

TEST(Antipodal, EveryFaceGraspOfALongBlockHolds) {
  // 150 x 35 x 30 mm block: every candidate is face to face. A teleport of the palm taken as a
  // velocity would fling the fingers through the block before the approach begins.
  const CheckCounts counts =
      CheckBest(MakeBox(Eigen::Vector3f(0.075f, 0.0175f, 0.015f)), 0.015, 0.095, 20);
  EXPECT_EQ(counts.checked, 20);
  EXPECT_EQ(counts.held, 20);
}

TEST(Antipodal, TopGraspsStayNearVerticalForARoundObject) {
  // GG-CNN's grasps are planar (4-DoF, approach along the view): on a sphere every axis through
  // the centre is antipodal, but only near-horizontal ones are kept as top grasps.
  const TriangleMesh ball = MakeEllipsoid(Eigen::Vector3f(0.03f, 0.03f, 0.03f));
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation().z() = 0.03;
  AntipodalSettings settings;
  EXPECT_LE(settings.max_approach_tilt_deg, 20.0);
  const auto grasps = SampleAntipodalGrasps(ball, pose, settings);
  ASSERT_GT(grasps.size(), 5u);
  const double max_tilt = std::sin(settings.max_approach_tilt_deg * 3.14159265358979 / 180.0);
  for (const auto& g : grasps) EXPECT_LE(std::abs(g.closing_axis.z()), max_tilt + 1e-9);
}

TEST(Antipodal, AnnotatorGraspsCloseHorizontallyAcrossAThinPlate) {
  // A 100 x 20 x 4 mm plate lying on the table, like a comb or a wrench: the sampler's defaults
  // (6 mm minimum centre height) give it no grasp, the annotator's give it grasps across its
  // 20 mm width, straight down, with the fingertips above the table.
  const TriangleMesh plate = MakeBox(Eigen::Vector3f(0.05f, 0.01f, 0.002f));
  const Eigen::Isometry3d pose(Eigen::Translation3d(0.0, 0.0, 0.002));
  EXPECT_TRUE(SampleAntipodalGrasps(plate, pose, AntipodalSettings{}).empty());
  const AntipodalSettings annotator = AnnotatorAntipodalSettings(0.6, 1);
  const auto grasps = SampleAntipodalGrasps(plate, pose, annotator);
  ASSERT_GE(grasps.size(), 8u);  // 100 mm of plate at 8 mm spacing
  for (const auto& g : grasps) {
    EXPECT_EQ(g.closing_axis.z(), 0.0);
    EXPECT_EQ(g.approach, -Eigen::Vector3d::UnitZ());
    EXPECT_NEAR(std::abs(g.closing_axis.y()), 1.0, 1e-9);
    EXPECT_NEAR(g.width_m, 0.020, 1e-6);
    // The fingertips stop 1 mm above the table and must still reach the contacts.
    EXPECT_GE(g.centre.z(), annotator.gripper.table_clearance_m - 1e-9);
  }
}

TEST(Antipodal, FingersMustFitBesideBothContacts) {
  // A 20 x 60 x 30 mm block with a 10 mm thick, 60 mm high wall 6 mm beside its +x face: a
  // 12 mm finger fits on the -x side only, so nothing may close across the block in x.
  TriangleMesh mesh = MakeBox(Eigen::Vector3f(0.01f, 0.03f, 0.015f));
  AppendMesh(mesh, Translated(MakeBox(Eigen::Vector3f(0.005f, 0.05f, 0.03f)),
                              Eigen::Vector3f(0.021f, 0.0f, 0.015f)));
  const Eigen::Isometry3d pose(Eigen::Translation3d(0.0, 0.0, 0.015));
  AntipodalSettings annotator = AnnotatorAntipodalSettings(0.6, 2);
  const auto across_block_in_x = [](const TruthGrasp& g) {
    return std::abs(g.closing_axis.x()) > 0.99 && std::abs(g.width_m - 0.020) < 1e-4;
  };
  annotator.check_finger_clearance = false;
  const auto unchecked = SampleAntipodalGrasps(mesh, pose, annotator);
  EXPECT_TRUE(std::any_of(unchecked.begin(), unchecked.end(), across_block_in_x));
  annotator.check_finger_clearance = true;
  const auto checked = SampleAntipodalGrasps(mesh, pose, annotator);
  int wall_pinches = 0;
  for (const auto& g : checked) {
    EXPECT_FALSE(across_block_in_x(g)) << g.centre.transpose();
    if (std::abs(g.closing_axis.x()) > 0.99 && std::abs(g.width_m - 0.010) < 1e-4) {
      ++wall_pinches;
      // The finger between block and wall must pass above the block (its tip 12 mm below the
      // centre, the block's top at 30 mm) or beside it (its 22 mm pad beyond the block's 30 mm).
      EXPECT_TRUE(g.centre.z() - 0.012 >= 0.030 - 1e-6 || std::abs(g.centre.y()) >= 0.041 - 1e-6)
          << g.centre.transpose();
    }
  }
  EXPECT_GT(wall_pinches, 0);
}

TEST(Antipodal, ProjectionMatchesThePinholeModel) {
  TruthGrasp g;
  g.centre = {0.0, 0.0, 0.05};
  g.closing_axis = {1.0, 0.0, 0.0};
  g.width_m = 0.04;
  const Intrinsics k = Intrinsics::D435();
  const CameraPose top = CameraPose::LookAt({0, 0, 0.45}, {0, 0, 0}, Eigen::Vector3d::UnitY());
  const auto rectangles = ProjectTruthGrasps({g}, k, top, 0.01);  // explicit margin
  ASSERT_EQ(rectangles.size(), 1u);
  EXPECT_NEAR(rectangles[0].centre().x(), k.cx, 1e-6);
  EXPECT_NEAR(rectangles[0].centre().y(), k.cy, 1e-6);
  EXPECT_NEAR(rectangles[0].length(), 0.05 * k.fx / 0.40, 1e-6);
  EXPECT_NEAR(rectangles[0].jaw(), rectangles[0].length() / 2, 1e-9);
  // Behind the camera: left out.
  const CameraPose away = CameraPose::LookAt({0, 0, 0.45}, {0, 0, 1.0});
  EXPECT_TRUE(ProjectTruthGrasps({g}, k, away).empty());
}

// One catalogue object placed as the scenarios place it (scenario seed 0).
class PlacedCatalogueObject {
 public:
  PlacedCatalogueObject(const std::string& name, Domain domain)
      : catalogue_(ObjectCatalogue::Load(DefaultCataloguePath())),
        scenario_(catalogue_, meshes_, Settings(name, domain)) {}
  const ObjectSpec& spec() const { return scenario_.scene().object(scenario_.object_id()).spec; }
  Eigen::Isometry3d pose() const { return scenario_.scene().ObjectPose(scenario_.object_id()); }
  const TableSettings& table() const { return scenario_.scene().table(); }

 private:
  static ScenarioSettings Settings(const std::string& name, Domain domain) {
    ScenarioSettings settings;
    settings.domain = domain;
    settings.object = name;
    return settings;
  }
  ObjectCatalogue catalogue_;
  MeshLibrary meshes_;
  Scenario scenario_;
};

TEST(Antipodal, CatalogueTapeRollHasPhysicallyCheckedGrasps) {
  const PlacedCatalogueObject tape("adhesive_tape", Domain::kTarget);
  AntipodalSettings antipodal;
  antipodal.friction = 1.2 * tape.spec().friction;
  const auto candidates = SampleAntipodalGrasps(*tape.spec().mesh, tape.pose(), antipodal);
  ASSERT_FALSE(candidates.empty());
  const auto held = CheckGraspsInPhysics(candidates, tape.spec(), tape.pose(), tape.table(),
                                         SimRobotSettings{}, 12, 3);
  EXPECT_FALSE(held.empty());
  // The tape's wall is thin: its grasps are narrow.
  for (const auto& g : held) EXPECT_LT(g.width_m, 0.03);
}

TEST(Antipodal, TrayWallsArePinchedOnAllFourSides) {
  // 4 mm walls against a 4 mm minimum width: float rounding made the short walls 3.9999998 mm
  // thick and dropped all their pinches, leaving only the long walls as truth.
  const PlacedCatalogueObject tray("tray", Domain::kSource);
  AntipodalSettings antipodal;
  ASSERT_DOUBLE_EQ(antipodal.min_width_m, 0.004);
  int along_length = 0, along_width = 0;
  for (const auto& g :
       SampleAntipodalGrasps(*tray.spec().mesh, Eigen::Isometry3d::Identity(), antipodal)) {
    EXPECT_NEAR(g.width_m, 0.004, 1e-5);
    if (std::abs(g.closing_axis.x()) > 0.99) ++along_length;  // a short wall, pinched
    if (std::abs(g.closing_axis.y()) > 0.99) ++along_width;   // a long wall
  }
  EXPECT_GT(along_length, 10);
  EXPECT_GT(along_width, 10);
}

TEST(Antipodal, HollowPipeHasGraspsAcrossItsDiameterThatHold) {
  // Pipe lying down, 40 mm outside, 4 mm wall. Taking only the first surface along each line gave
  // wall pinches alone; fingers closing from outside meet the far outer wall, 40 mm away.
  const PlacedCatalogueObject pipe("pipe", Domain::kSource);
  const auto candidates =
      SampleAntipodalGrasps(*pipe.spec().mesh, pipe.pose(), AntipodalSettings{});
  std::vector<TruthGrasp> across;
  int pinches = 0;
  for (const auto& g : candidates) {
    if (std::abs(g.width_m - 0.040) < 0.002) across.push_back(g);
    if (g.width_m < 0.006) ++pinches;
  }
  EXPECT_GT(pinches, 0);  // the wall pinches are still candidates
  ASSERT_GE(across.size(), 4u);
  PhysicsCheckTally tally;
  const auto held = CheckGraspsInPhysics(across, pipe.spec(), pipe.pose(), pipe.table(),
                                         SimRobotSettings{}, 4, 4, &tally);
  EXPECT_EQ(tally.checked, 4);
  EXPECT_GE(held.size(), 3u);
}

}  // namespace
}  // namespace eta::sim

namespace eta::sim {
namespace {

TEST(Antipodal, ProjectedTruthLandsOnTheRenderedObject) {
  auto context = CreateHeadlessContext();
  SimScene scene;
  auto box = std::make_shared<TriangleMesh>(MakeBox(Eigen::Vector3f(0.02f, 0.035f, 0.02f)));
  const ObjectSpec spec{"box", "box", box, {0.8f, 0.2f, 0.2f}, 0.08, 0.9, nullptr};
  const uint32_t id = scene.AddObject(
      spec, 0.03, -0.02, Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()).toRotationMatrix());
  scene.Settle();
  SimRobot robot(scene);
  auto& camera = static_cast<SimCamera&>(robot.camera());
  const Eigen::Vector3d centre = scene.ObjectBounds(id).center();
  camera.set_pose(CameraPose::LookAt(centre + Eigen::Vector3d(0.05, 0.02, 0.5), centre));
  const Frame frame = camera.Capture();
  const cv::Mat mask = frame.instance_ids == static_cast<int>(id);
  const auto grasps = SampleAntipodalGrasps(*box, scene.ObjectPose(id), AntipodalSettings{});
  const auto rectangles = ProjectTruthGrasps(grasps, frame.intrinsics, frame.pose);
  ASSERT_FALSE(rectangles.empty());
  for (const auto& r : rectangles) {
    const Eigen::Vector2d c = r.centre();
    EXPECT_GT(mask.at<uint8_t>(static_cast<int>(std::lround(c.y())),
                               static_cast<int>(std::lround(c.x()))),
              0)
        << "rectangle centre " << c.transpose() << " is off the object";
  }
}

}  // namespace
}  // namespace eta::sim
