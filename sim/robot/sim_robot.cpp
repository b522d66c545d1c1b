#include "sim/robot/sim_robot.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "engine/core/error.hpp"
#include "sim/world/scene_renderer.hpp"

namespace eta::sim {
namespace {

// Gripper geometry in the TCP frame (z = approach, x = closing axis); metres.
constexpr double kFingerHalfThickness = 0.006;  // along x
constexpr double kFingerHalfWidth = 0.011;      // along y: the jaw pad
constexpr double kFingerHalfLength = 0.022;     // along z
constexpr double kFingerCentreZ = -0.010;       // fingertips reach 12 mm past the TCP
const Eigen::Vector3d kPalmHalfExtents(0.055, 0.02, 0.02);
constexpr double kPalmCentreZ = kFingerCentreZ - kFingerHalfLength - 0.02;
constexpr double kFingerMass = 0.05;

uint64_t MixSeed(uint64_t seed, uint64_t sequence) {
  // splitmix64 of the pair: decorrelated noise streams per frame.
  uint64_t z = seed * 0x9E3779B97F4A7C15ull + sequence + 0x632BE59BD9B4E019ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// The noise of a picture is drawn from the scene's seed and the camera pose (0.1 mm and 1e-4
// grid), not from how many pictures came before: whichever order a strategy or method visits the
// viewpoints of a placement in, it sees the same picture at each of them (common random numbers,
// so their comparisons are paired; docs/method.md §8).
uint64_t PoseNoiseSeed(uint64_t seed, const CameraPose& pose) {
  const Eigen::Matrix4d m = pose.camera_to_world.matrix();
  uint64_t key = seed;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c)
      key = MixSeed(key, static_cast<uint64_t>(std::llround(m(r, c) * 1e4)));
  return key;
}

JointVector HomeJoints() {
  JointVector q;
  q << std::numbers::pi / 2, -std::numbers::pi / 2, std::numbers::pi / 2, -std::numbers::pi / 2,
      -std::numbers::pi / 2, 0.0;
  return q;
}

}  // namespace

SimCamera::SimCamera(const SimScene& scene, const SimRobotSettings& settings)
    : scene_(scene),
      intrinsics_(settings.intrinsics),
      noise_(settings.depth_noise),
      light_(settings.light),
      seed_(settings.seed) {}

SimCamera::~SimCamera() = default;

Frame SimCamera::Capture() {
  if (!renderer_) renderer_ = std::make_unique<SceneRenderer>();
  RenderRequest request;
  request.intrinsics = intrinsics_;
  request.pose = pose_;
  request.light = light_;
  RenderImages images = renderer_->Render(scene_.Drawables(), request);
  Frame frame;
  frame.rgb = std::move(images.rgb);
  frame.depth = noise_.enabled ? ApplyDepthNoise(images.depth, noise_, PoseNoiseSeed(seed_, pose_))
                               : std::move(images.depth);
  frame.instance_ids = std::move(images.instance_ids);
  frame.intrinsics = intrinsics_;
  frame.pose = pose_;
  frame.stamp_s = scene_.physics().time_s();
  frame.sequence = sequence_++;
  return frame;
}

SimRobot::SimRobot(SimScene& scene, const SimRobotSettings& settings)
    : scene_(scene), settings_(settings), camera_(scene, settings) {
  if (!(settings.gripper.max_opening_m > 0.01 && settings.gripper.max_opening_m < 0.5)) {
    Fail(ErrorKind::kInvalid, "gripper settings",
         "max opening must be within 0.01..0.5 m, got " +
             std::to_string(settings.gripper.max_opening_m));
  }
  arm_.set_base_to_world(settings.base_to_world);
  arm_.set_flange_to_tcp(Eigen::Isometry3d(Eigen::Translation3d(0, 0, settings.flange_to_tcp_m)));
  home_ = HomeJoints();
  joints_ = home_;
  tcp_to_palm_ = Eigen::Translation3d(0, 0, kPalmCentreZ);

  palm_mesh_ = std::make_shared<TriangleMesh>(MakeBox(kPalmHalfExtents.cast<float>()));
  finger_mesh_ = std::make_shared<TriangleMesh>(
      MakeBox(Eigen::Vector3f(kFingerHalfThickness, kFingerHalfWidth, kFingerHalfLength)));
  // Consecutive DH frame origins are rigidly connected: one box per link, sized once.
  const auto frames = arm_.FramesInBase(home_);
  Eigen::Vector3d previous = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < frames.size(); ++i) {
    const double length = (frames[i].translation() - previous).norm();
    if (length > 1e-6) {
      link_meshes_[i] = std::make_shared<TriangleMesh>(
          MakeBox(Eigen::Vector3f(0.035f, 0.035f, static_cast<float>(length / 2))));
    }
    previous = frames[i].translation();
  }

  PhysicsWorld& world = scene_.physics();
  const Eigen::Isometry3d tcp = arm_.Forward(home_);
  palm_ = world.AddBox(kPalmHalfExtents, 0.0, 0.8, tcp * tcp_to_palm_);
  world.SetKinematic(palm_, true);
  const double half_gap = settings.gripper.max_opening_m / 2 + kFingerHalfThickness;
  const Eigen::Vector3d finger_half(kFingerHalfThickness, kFingerHalfWidth, kFingerHalfLength);
  const Eigen::Isometry3d palm_pose = tcp * tcp_to_palm_;
  const double finger_z_in_palm = kFingerCentreZ - kPalmCentreZ;
  left_finger_ = world.AddBox(finger_half, kFingerMass, settings.gripper.finger_friction,
                              palm_pose * Eigen::Translation3d(-half_gap, 0, finger_z_in_palm));
  right_finger_ = world.AddBox(finger_half, kFingerMass, settings.gripper.finger_friction,
                               palm_pose * Eigen::Translation3d(half_gap, 0, finger_z_in_palm));
  const Eigen::Isometry3d slide_frame(Eigen::Translation3d(0, 0, finger_z_in_palm));
  const double t = kFingerHalfThickness, open = settings.gripper.max_opening_m / 2 + t;
  left_joint_ = world.AddPrismaticJoint(palm_, left_finger_, slide_frame,
                                        Eigen::Isometry3d::Identity(), -open, -t);
  right_joint_ = world.AddPrismaticJoint(palm_, right_finger_, slide_frame,
                                         Eigen::Isometry3d::Identity(), t, open);
  world.DriveJoint(left_joint_, 0.0, settings.gripper.finger_force_n);
  world.DriveJoint(right_joint_, 0.0, settings.gripper.finger_force_n);
  camera_.set_pose(CameraPoseForFlange(arm_.Forward(home_) * arm_.flange_to_tcp().inverse()));
}

SimRobot::~SimRobot() = default;

CameraPose SimRobot::CameraPoseForFlange(const Eigen::Isometry3d& flange_in_world) const {
  CameraPose pose;
  pose.camera_to_world = flange_in_world * settings_.flange_to_camera;
  return pose;
}

bool SimRobot::CameraPoseReachable(const CameraPose& pose) const {
  return !arm_.SolveFlange(pose.camera_to_world * settings_.flange_to_camera.inverse()).empty();
}

GraspMotion SimRobot::grasp_motion() const {
  const GripperSettings& g = settings_.gripper;
  GraspMotion motion;
  motion.insertion_m = g.insertion_m;
  motion.table_clearance_m = g.table_clearance_m;
  motion.table_height_m = 0.0;  // the table top is z = 0
  motion.fingertip_reach_m = kFingerCentreZ + kFingerHalfLength;
  motion.finger_outer_half_span_m = g.max_opening_m / 2 + 2 * kFingerHalfThickness;
  motion.pad_half_width_m = kFingerHalfWidth;
  motion.finger_thickness_m = 2 * kFingerHalfThickness;
  motion.finger_length_m = 2 * kFingerHalfLength;
  motion.pre_grasp_distance_m = g.pre_grasp_distance_m;
  motion.lift_m = g.lift_m;
  return motion;
}

std::optional<GraspPoses> SimRobot::PlannedPoses(const WorldGrasp& grasp) const {
  return ReachableGraspPoses(grasp, grasp_motion(),
                             [this](const Eigen::Isometry3d& tcp) { return arm_.Reachable(tcp); });
}

bool SimRobot::GraspReachable(const WorldGrasp& grasp) const {
  return PlannedPoses(grasp).has_value();
}

MotionResult SimRobot::MoveCameraTo(const CameraPose& pose) {
  const Eigen::Isometry3d flange = pose.camera_to_world * settings_.flange_to_camera.inverse();
  const auto q = arm_.SolveFlangeNearest(flange, joints_);
  if (!q) return {false, "camera pose unreachable by the arm (no IK solution within joint limits)"};
  joints_ = *q;
  camera_.set_pose(CameraPoseForFlange(arm_.Forward(joints_) * arm_.flange_to_tcp().inverse()));
  // The gripper rides along, open, so the 3D view shows it where the arm is.
  PlaceGripper(arm_.Forward(joints_), settings_.gripper.max_opening_m);
  return {true, ""};
}

MotionResult SimRobot::Home() {
  joints_ = home_;
  PlaceGripper(arm_.Forward(joints_), settings_.gripper.max_opening_m);
  camera_.set_pose(CameraPoseForFlange(arm_.Forward(joints_) * arm_.flange_to_tcp().inverse()));
  return {true, ""};
}

void SimRobot::PlaceGripper(const Eigen::Isometry3d& tcp, double opening_m) {
  PhysicsWorld& world = scene_.physics();
  const Eigen::Isometry3d palm = tcp * tcp_to_palm_;
  const double half_gap =
      std::clamp(opening_m, 0.0, settings_.gripper.max_opening_m) / 2 + kFingerHalfThickness;
  const double finger_z = kFingerCentreZ - kPalmCentreZ;
  world.SetPose(palm_, palm);
  world.SetPose(left_finger_, palm * Eigen::Translation3d(-half_gap, 0, finger_z));
  world.SetPose(right_finger_, palm * Eigen::Translation3d(half_gap, 0, finger_z));
}

void SimRobot::StepGripper(const Eigen::Isometry3d& tcp, const FingerCommand& command) {
  // The two fingers of a 2F gripper are mechanically coupled: a weak servo keeps their mid-point on
  // the palm centre line. Holding an opening is a stiff position servo; closing is a velocity
  // command with the force limit, so a blocked finger presses with at most that force.
  PhysicsWorld& world = scene_.physics();
  const GripperSettings& g = settings_.gripper;
  const double left = world.JointPosition(left_joint_), right = world.JointPosition(right_joint_);
  const double centre_correction = -2.0 * 0.5 * (left + right);
  double left_velocity, right_velocity, force;
  if (command.close) {
    left_velocity = command.value;
    right_velocity = -command.value;
    force = g.finger_force_n;
  } else {
    const double target = command.value / 2 + kFingerHalfThickness;
    left_velocity = std::clamp(20.0 * (-target - left), -0.3, 0.3);
    right_velocity = std::clamp(20.0 * (target - right), -0.3, 0.3);
    force = 4.0 * g.finger_force_n;
  }
  world.DriveJoint(left_joint_, left_velocity + centre_correction, force);
  world.DriveJoint(right_joint_, right_velocity + centre_correction, force);
  world.MoveKinematic(palm_, tcp * tcp_to_palm_);
  world.Step();
  if (step_observer_) step_observer_(phase_);
}

void SimRobot::MovePalmLinear(const Eigen::Isometry3d& from, const Eigen::Isometry3d& to,
                              double seconds, const FingerCommand& command) {
  const int steps =
      std::max(1, static_cast<int>(std::lround(seconds / scene_.physics().time_step_s())));
  const Eigen::Quaterniond qa(from.linear()), qb(to.linear());
  for (int i = 1; i <= steps; ++i) {
    const double s = static_cast<double>(i) / steps;
    Eigen::Isometry3d tcp = Eigen::Isometry3d::Identity();
    tcp.linear() = qa.slerp(s, qb).toRotationMatrix();
    tcp.translation() = (1 - s) * from.translation() + s * to.translation();
    StepGripper(tcp, command);
  }
  if (const auto q = arm_.SolveNearest(to, joints_)) joints_ = *q;
}

double SimRobot::FingerGap() const {
  const PhysicsWorld& world = scene_.physics();
  return world.JointPosition(right_joint_) - world.JointPosition(left_joint_) -
         2 * kFingerHalfThickness;
}

GraspOutcome SimRobot::ExecuteGrasp(const WorldGrasp& grasp) {
  GraspOutcome outcome;
  if (!HasFiniteAxes(grasp)) {
    outcome.message = "grasp has non-finite or zero axes";
    return outcome;
  }
  const GripperSettings& g = settings_.gripper;
  const auto poses = PlannedPoses(grasp);
  if (!poses) {
    outcome.result = GraspResult::kUnreachable;
    outcome.message = "grasp, pre-grasp or lift pose unreachable by the arm";
    return outcome;
  }
  if (grasp.opening_m > g.max_opening_m) {
    outcome.result = GraspResult::kUnreachable;
    outcome.message = "grasp needs a wider opening than the gripper has";
    return outcome;
  }
  const Eigen::Isometry3d& pre = poses->pre_grasp;
  const Eigen::Isometry3d& tcp = poses->grasp;
  const Eigen::Isometry3d& lift = poses->lift;
  outcome.attempted = true;
  PhysicsWorld& world = scene_.physics();
  if (const auto q = arm_.SolveNearest(pre, joints_)) joints_ = *q;
  // Objects the fingers might touch: remember where each was.
  std::vector<double> start_height;
  for (const auto& o : scene_.objects()) {
    start_height.push_back(scene_.ObjectPose(o.instance_id).translation().z());
  }

  const double approach_gap = grasp.ApproachOpening(g.max_opening_m);
  PlaceGripper(pre, approach_gap);
  phase_ = "approach";
  MovePalmLinear(pre, tcp, 0.5, {false, approach_gap});
  phase_ = "close";
  // Close with the force limit until the fingers stall (on the object) or meet. Stalled = no
  // closing progress of more than 0.1 mm for 0.1 s: fingers pressing on a light object chatter by
  // a millimetre, which a per-step stillness test never sees as a stall.
  double narrowest_gap = FingerGap();
  int stalled = 0;
  const int close_steps = static_cast<int>(std::lround(1.5 / scene_.physics().time_step_s()));
  const int stall_steps = static_cast<int>(std::lround(0.1 / scene_.physics().time_step_s()));
  for (int step = 0; step < close_steps && stalled < stall_steps; ++step) {
    StepGripper(tcp, {true, g.closing_speed_mps});
    const double gap = FingerGap();
    if (gap < narrowest_gap - 1e-4) {
      narrowest_gap = gap;
      stalled = 0;
    } else {
      ++stalled;
    }
  }
  // Friction-limited hold. Bullet's contact friction between force-limited fingers and a light
  // convex hull slips or chatters depending on the step size, so instead: once both fingers press
  // on the same object with contact normals inside the friction cone of the closing axis, the
  // object is welded to the palm with a breaking impulse equal to what friction can deliver per
  // step (2 mu F dt). A hold needing more than friction breaks the weld, as a slip would.
  int weld = -1;
  const Eigen::Vector3d closing = tcp.linear().col(0);
  for (const auto& o : scene_.objects()) {
    const double mu = g.finger_friction * o.spec.friction;
    const double cone_cos = std::cos(std::atan(mu));
    const auto pressing = [&](int finger) {
      const auto points = world.ContactPoints(finger, o.body);
      if (points.empty()) return false;
      Eigen::Vector3d mean = Eigen::Vector3d::Zero();
      for (const auto& p : points) mean += p.normal;
      return mean.norm() > 1e-9 && std::abs(mean.normalized().dot(closing)) >= cone_cos;
    };
    if (pressing(left_finger_) && pressing(right_finger_)) {
      weld = world.AddWeld(palm_, o.body, 2.0 * mu * g.finger_force_n * world.time_step_s());
      outcome.message = "closed on " + o.spec.name;
      break;
    }
  }
  const FingerCommand squeeze{true, 0.02};
  phase_ = "lift";
  MovePalmLinear(tcp, lift, g.lift_m / 0.1, squeeze);  // 0.1 m/s
  phase_ = "hold";
  const int hold_steps = static_cast<int>(std::lround(g.hold_s / world.time_step_s()));
  for (int i = 0; i < hold_steps; ++i) StepGripper(lift, squeeze);
  outcome.finger_gap_m = FingerGap();
  // Success: some object is off the table and still between the fingers.
  for (size_t i = 0; i < scene_.objects().size(); ++i) {
    const uint32_t id = scene_.objects()[i].instance_id;
    const Eigen::AlignedBox3d bounds = scene_.ObjectBounds(id);
    const double rise = scene_.ObjectPose(id).translation().z() - start_height[i];
    const bool off_table = bounds.min().z() > 0.01 && rise > 0.5 * g.lift_m;
    // Still between the fingers: touching them (the bounding-box centre of a ring or a mug is not
    // between the fingers even when it is held).
    const bool between = outcome.finger_gap_m > 0.001 &&
                         (!world.ContactPoints(left_finger_, scene_.objects()[i].body).empty() ||
                          !world.ContactPoints(right_finger_, scene_.objects()[i].body).empty());
    outcome.lifted_m = std::max(outcome.lifted_m, rise);
    if (off_table && between) outcome.success = true;
  }
  const bool weld_held = weld >= 0 && world.WeldIntact(weld);
  world.RemoveWeld(weld);
  if (!weld_held) outcome.success = false;
  outcome.result = outcome.success                            ? GraspResult::kLifted
                   : weld < 0 && outcome.finger_gap_m > 0.001 ? GraspResult::kOutsideFrictionCone
                   : outcome.finger_gap_m <= 0.001            ? GraspResult::kClosedOnNothing
                                                              : GraspResult::kSlipped;
  outcome.message = outcome.success ? "lifted and held"
                    : outcome.result == GraspResult::kOutsideFrictionCone
                        ? "fingers touched the object outside the friction cone"
                    : outcome.result == GraspResult::kClosedOnNothing
                        ? "fingers closed on nothing"
                        : "object slipped out during the lift or the hold";
  // Release and park the gripper: the attempt is over, the object falls where it falls.
  phase_ = "release";
  const int release_steps = static_cast<int>(std::lround(0.5 / scene_.physics().time_step_s()));
  for (int i = 0; i < release_steps; ++i) StepGripper(lift, {false, g.max_opening_m});
  phase_ = "idle";
  return outcome;
}

std::vector<Drawable> SimRobot::Drawables() const {
  std::vector<Drawable> items;
  const Eigen::Vector3f link_colour(0.55f, 0.62f, 0.72f);
  const auto frames = arm_.FramesInBase(joints_);
  Eigen::Vector3d previous = arm_.base_to_world().translation();
  for (size_t i = 0; i < frames.size(); ++i) {
    const Eigen::Vector3d next = arm_.base_to_world() * frames[i].translation();
    const Eigen::Vector3d segment = next - previous;
    if (link_meshes_[i] && segment.norm() > 1e-6) {
      Drawable d;
      d.mesh = link_meshes_[i];
      d.pose.linear() =
          Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), segment).toRotationMatrix();
      d.pose.translation() = 0.5 * (previous + next);
      d.colour = link_colour;
      items.push_back(d);
    }
    previous = next;
  }
  const PhysicsWorld& world = scene_.physics();
  const Eigen::Vector3f dark(0.15f, 0.15f, 0.15f);
  items.push_back(
      {palm_mesh_, world.Pose(palm_), {0.25f, 0.25f, 0.28f}, 0, SurfacePattern::kFlat, 0.05f});
  items.push_back({finger_mesh_, world.Pose(left_finger_), dark, 0, SurfacePattern::kFlat, 0.05f});
  items.push_back({finger_mesh_, world.Pose(right_finger_), dark, 0, SurfacePattern::kFlat, 0.05f});
  return items;
}

}  // namespace eta::sim
