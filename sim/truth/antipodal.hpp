#pragma once
// Ground-truth grasps in simulation (docs/method.md §8): antipodal grasps computed on the object
// mesh (two surface points whose normals oppose each other within the friction cone, opening within
// the gripper's range), each checked by executing it in Bullet with the simulated gripper, and
// projected into any view as Cornell-style rectangles for the rectangle metric.
#include <Eigen/Geometry>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "engine/geometry/camera.hpp"
#include "engine/grasp/grasp.hpp"
#include "sim/assets/mesh.hpp"
#include "sim/robot/sim_robot.hpp"
#include "sim/world/scene.hpp"

namespace eta::sim {

// The simulated 2F gripper's fingers for the clearance check, in its grasp frame (x = closing
// axis, z = approach): the numbers of sim/robot/sim_robot.cpp, where the Bullet gripper is built.
// The palm is left out, as an annotator leaves it out: the simulated palm sits 32 mm above the
// grasp centre, which would rule out the equator of a 67 mm ball and all but the top of a standing
// bottle.
struct GripperBody {
  double finger_thickness_m = 0.012;  // along the closing axis
  double finger_width_m = 0.022;      // the jaw pad, across the closing axis
  double fingertip_reach_m = 0.012;   // fingertips reach this far past the grasp centre
  // A finger stands this far outside its contact: nearer surfaces count as the contact's own, not
  // as obstacles. A flat pad meets a concave wall at its edges first (1.6 mm before the contact
  // in a tape roll's 38 mm hole, 1.8 mm in a mug), and a ball bulges 3 mm under a pad 24 degrees
  // off its equator; 1 mm left the tape roll and the mug without any truth.
  double contact_gap_m = 0.003;
  // Fingertips may come down to this height above the table top (z = 0): low enough for the
  // 2.5 mm high contacts of a 5 mm comb that an annotator still draws. The planar execution keeps
  // the same clearance (docs/method.md §1).
  double table_clearance_m = 0.001;
};

struct AntipodalSettings {
  int surface_samples = 800;   // points drawn on the surface (area-weighted)
  double friction = 0.8;       // Coulomb coefficient of the object-finger pair
  double min_width_m = 0.004;  // thinner than this is not a grasp
  double max_width_m = 0.075;  // leave room inside the 2F-85's 85 mm
  // Approach within this of straight down: planar (4-DoF) top grasps, the form GG-CNN predicts.
  // 50 degrees let in steep pinches on round objects that fingers squeeze out (checks.json of
  // `eta dataset generate`: 30.8 % of the checked grasps held at 50, 41.4 % at 20).
  double max_approach_tilt_deg = 20;
  double min_centre_height_m = 0.006;   // fingertips need room above the table
  double duplicate_distance_m = 0.008;  // non-maximum suppression radius ...
  double duplicate_angle_deg = 15;      // ... and angle
  uint64_t seed = 0;

  // What an annotator checks besides the cone and the opening (AnnotatorAntipodalSettings turns
  // these on; off by default, so the candidates the physics checks and the dataset generator draw
  // from stay what they were).
  //
  // Top-down planar grasps, the form GG-CNN predicts: the closing line is the horizontal part of
  // the inward normal (exactly horizontal, approach straight down) and only faces whose normal
  // can lie in the friction cone of a horizontal line are sampled, so the samples of a comb or a
  // wrench land on its edges rather than its flat top.
  bool horizontal_closing = false;
  // The gripper swept down its approach from above the object to the grasp depth must not meet
  // the object anywhere but at the contacts, nor go below the table (GripperBody).
  bool check_finger_clearance = false;
  GripperBody gripper;
};

struct TruthGrasp {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();         // world, between the contacts
  Eigen::Vector3d closing_axis = Eigen::Vector3d::UnitX();  // world, unit, contact 1 -> contact 2
  Eigen::Vector3d approach = -Eigen::Vector3d::UnitZ();     // world, unit, perpendicular to closing
  double width_m = 0.0;                                     // contact separation
  double quality = 0.0;  // antipodality: min over both contacts of cos(normal, axis)
  bool checked = false;  // executed in physics
  bool held = false;     // ... and the object was lifted and held
};

// Geometric candidates for the mesh at `mesh_pose` (world), best antipodality first, duplicates
// suppressed. Each surface sample pairs with the first surface behind it along its inward normal
// (a wall pinch) and, when it faces outward along that line, also with the last one (fingers
// closing from outside across a hollow). With check_finger_clearance, a grasp the gripper cannot
// reach neither is kept nor suppresses its neighbours. Deterministic for a seed.
std::vector<TruthGrasp> SampleAntipodalGrasps(const TriangleMesh& mesh,
                                              const Eigen::Isometry3d& mesh_pose,
                                              const AntipodalSettings& settings);

// The settings of annotator-like ground truth (docs/method.md §8): every check above on, a
// sample count that gives small objects dozens of grasps, and the table check instead of a
// minimum centre height. `friction` is the object-finger pair's coefficient.
AntipodalSettings AnnotatorAntipodalSettings(double friction, uint64_t seed);

// What the physics checks of a set of candidates came to (for reports: which grasps fail, why).
struct PhysicsCheckTally {
  int unreachable = 0;  // skipped before any motion: pose or pre-grasp outside the arm's reach
  int checked = 0;
  int held = 0;
  std::map<std::string, int> failures;  // GraspOutcome::message -> count
  void Add(const PhysicsCheckTally& other);
};

// Executes each candidate (best first) in a fresh copy of the tabletop (same table, the object at
// the same pose) with the simulated gripper; returns up to `max_kept` grasps that held, having
// tried at most `max_checked`. `tally`, when given, accumulates the outcomes.
std::vector<TruthGrasp> CheckGraspsInPhysics(const std::vector<TruthGrasp>& candidates,
                                             const ObjectSpec& object,
                                             const Eigen::Isometry3d& object_pose,
                                             const TableSettings& table,
                                             const SimRobotSettings& robot, int max_checked,
                                             int max_kept, PhysicsCheckTally* tally = nullptr);

// The grasp as the robot would execute it: the contact centre, moved back against the approach by
// the gripper's insertion so that SimRobot lands the TCP on the centre.
WorldGrasp ToWorldGrasp(const TruthGrasp& grasp, const GripperSettings& gripper);

// Rectangles in a view (GG-CNN convention: length = projected opening + margin, jaw = length / 2);
// grasps whose centre projects outside the image or behind the camera are left out.
std::vector<GraspRectangle> ProjectTruthGrasps(const std::vector<TruthGrasp>& grasps,
                                               const Intrinsics& intrinsics, const CameraPose& pose,
                                               double opening_margin_m = 0.005);

}  // namespace eta::sim
