#pragma once
// How a grasp seen in an image becomes the motion a robot executes (docs/method.md §1,
// "Execution"). GG-CNN predicts planar grasps: a rectangle rotated about the image axis. The
// robot executes them as planar grasps on the table: approach straight down, closing axis on the
// table plane, the fingertips straddling the seen surface. The simulated arm, the ROS robot and the
// reachability criterion all take their poses from PlanGraspPoses, so what the filter checks is
// what the arm does.
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <functional>
#include <optional>
#include <string>

#include "engine/geometry/camera.hpp"
#include "engine/grasp/grasp.hpp"

namespace eta {

// A parallel-jaw grasp in the world frame, ready to execute.
struct WorldGrasp {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();         // the seen surface point, metres
  Eigen::Vector3d approach = -Eigen::Vector3d::UnitZ();     // unit, direction of travel
  Eigen::Vector3d closing_axis = Eigen::Vector3d::UnitX();  // unit, perpendicular to approach
  double opening_m = 0.0;                                   // finger separation needed
  // How far the fingers stand apart while they come down; <= 0: the opening + 20 mm.
  double approach_opening_m = 0.0;

  double ApproachOpening(double max_opening_m) const {
    return std::min(max_opening_m, approach_opening_m > 0 ? approach_opening_m : opening_m + 0.02);
  }
};

// How an executed grasp ended (docs/method.md §1, "Why grasps fail").
enum class GraspResult {
  kNotExecuted,          // nothing was decided, or the grasp was invalid
  kUnreachable,          // pre-grasp, grasp or lift pose out of the arm's reach (or refused)
  kLifted,               // off the table and still between the fingers after the hold
  kClosedOnNothing,      // the fingers met without touching the object
  kOutsideFrictionCone,  // touched, but the contacts could not squeeze it along the closing axis
  kSlipped,              // squeezed, then lost during the lift or the hold
};
const char* ToString(GraspResult result);  // "lifted", "closed-on-nothing", ...
// Error(kInvalid) naming `what` and the accepted names.
GraspResult ParseGraspResult(const std::string& text, const std::string& what = "grasp result");

// False when the centre or an axis is not finite, or the approach is the zero vector: nothing
// can be planned from it.
bool HasFiniteAxes(const WorldGrasp& grasp);

// kVertical: approach along world -Z, closing axis carried onto the table plane (the default,
// chosen on validation objects; docs/results.md "Grasp execution"). kCamera: approach along the
// optical axis of the view that saw the grasp (the first reading of the paper).
enum class GraspApproach { kVertical, kCamera };
const char* ToString(GraspApproach approach);  // "vertical" | "camera"
// Error(kInvalid) naming `what` and the accepted names.
GraspApproach ParseGraspApproach(const std::string& text,
                                 const std::string& what = "grasp approach");

// The world grasp for a camera-frame grasp seen from `camera`.
// Vertical: centre = the de-projected point; the two finger ends of the image rectangle are cast
// as rays onto the horizontal plane through that point, and the line between the hits is the
// closing axis and the opening (for a top-down view this is the camera reading exactly; for an
// oblique view it undoes the foreshortening of the image). Camera: the camera-frame grasp rotated
// into the world. The opening is capped at `max_opening_m` (the fingers open fully); the fingers
// approach `approach_margin_m` wider than it.
WorldGrasp ExecutableGrasp(const CameraGrasp& grasp, const CameraPose& camera,
                           GraspApproach approach, double max_opening_m,
                           double approach_margin_m = 0.02);

// What a robot does with a world grasp: the gripper's geometry and its motion settings.
struct GraspMotion {
  // The TCP goes this far past the seen surface along the approach (the finger depth).
  double insertion_m = 0.015;
  // The fingertips stay this far above the table top (z = table_height_m): as far down as the
  // annotator's fingers may go (docs/method.md §8), so a 5 mm comb is pinched 1-5 mm up.
  double table_clearance_m = 0.001;
  double table_height_m = 0.0;
  // Gripper geometry in the TCP frame (z = approach, x = closing): fingertips reach this far past
  // the TCP; the outer finger faces at full opening and the pad's half width bound the footprint.
  double fingertip_reach_m = 0.012;
  double finger_outer_half_span_m = 0.0545;
  double pad_half_width_m = 0.011;
  double finger_thickness_m = 0.012;   // along the closing axis (drawing the gripper's ghost)
  double finger_length_m = 0.044;      // along the approach
  double pre_grasp_distance_m = 0.10;  // back along the approach
  double lift_m = 0.10;                // straight up
};

// TCP poses (z = approach, x = closing axis, y = z x x) of one execution.
struct GraspPoses {
  Eigen::Isometry3d pre_grasp = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d grasp = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d lift = Eigen::Isometry3d::Identity();
};

// The three poses. The grasp pose is the centre moved `insertion_m` along the approach, raised
// (back along the approach when it points down, else straight up) until the lowest fingertip
// corner is `table_clearance_m` above the table. `half_turn` turns the gripper by pi about the
// approach: the same grasp for a symmetric parallel-jaw gripper, often another arm configuration.
GraspPoses PlanGraspPoses(const WorldGrasp& grasp, const GraspMotion& motion,
                          bool half_turn = false);

// The first of the two half-turn twins whose three poses all satisfy `reachable` (one arm pose per
// TCP pose, e.g. inverse kinematics within joint limits); empty when neither does or the grasp has
// non-finite or zero axes.
std::optional<GraspPoses> ReachableGraspPoses(
    const WorldGrasp& grasp, const GraspMotion& motion,
    const std::function<bool(const Eigen::Isometry3d&)>& reachable);

// The two fingers as boxes at a TCP pose with the fingers `gap_m` apart: 8 corners each, corner i
// at (x, y, z) = (bit 0, bit 1, bit 2) of i from the box's low to its high side in the TCP frame;
// bit 2 set = the fingertip face. For the workbench's ghost gripper and its footprint in a view.
std::array<std::array<Eigen::Vector3d, 8>, 2> FingerBoxCorners(const Eigen::Isometry3d& tcp,
                                                               double gap_m,
                                                               const GraspMotion& motion);

}  // namespace eta
