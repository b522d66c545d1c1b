#pragma once
// A 6-DOF arm with the UR-family geometry (UR5e by default): standard (distal) Denavit-Hartenberg
// forward kinematics, the closed-form analytic inverse kinematics (up to 8 solutions), joint
// limits, a flange -> TCP tool offset and the base pose in the world.
//
// Frames: FK of the DH chain gives the flange (tool0) in the arm base frame; the world pose of
// the TCP is base_to_world * flange_in_base(q) * flange_to_tcp.
#include <Eigen/Geometry>
#include <array>
#include <optional>
#include <vector>

namespace eta {

using JointVector = Eigen::Matrix<double, 6, 1>;

// Standard DH: T_i = Rz(theta_i + theta_offset_i) * Tz(d_i) * Tx(a_i) * Rx(alpha_i).
// The analytic solver assumes the UR structure: a1 = a4 = a5 = a6 = 0, d2 = d3 = 0,
// alpha = [pi/2, 0, 0, pi/2, -pi/2, 0] and zero theta offsets (checked by the constructor).
struct DhParameters {
  std::array<double, 6> d{};
  std::array<double, 6> a{};
  std::array<double, 6> alpha{};

  // Universal Robots' published UR5e parameters (metres, radians).
  static DhParameters Ur5e();
};

struct JointLimits {
  JointVector lower;
  JointVector upper;

  // +-2 pi on every joint except the elbow (joint 3), +-pi: the UR5e's factory limits.
  static JointLimits Ur5eDefault();
  bool Contains(const JointVector& q, double tolerance = 1e-9) const;
};

class ArmKinematics {
 public:
  // Throws eta::Error(kInvalid) when the DH parameters are not UR-shaped or the limits are
  // inverted / not finite.
  explicit ArmKinematics(DhParameters dh = DhParameters::Ur5e(),
                         JointLimits limits = JointLimits::Ur5eDefault());

  const DhParameters& dh() const { return dh_; }
  const JointLimits& limits() const { return limits_; }
  void set_limits(const JointLimits& limits);

  const Eigen::Isometry3d& base_to_world() const { return base_to_world_; }
  void set_base_to_world(const Eigen::Isometry3d& base_to_world) { base_to_world_ = base_to_world; }
  const Eigen::Isometry3d& flange_to_tcp() const { return flange_to_tcp_; }
  void set_flange_to_tcp(const Eigen::Isometry3d& flange_to_tcp) { flange_to_tcp_ = flange_to_tcp; }

  // Flange in the base frame, and the transforms of every DH frame 1..6 in the base frame.
  Eigen::Isometry3d FlangeInBase(const JointVector& q) const;
  std::array<Eigen::Isometry3d, 6> FramesInBase(const JointVector& q) const;
  // TCP in the world.
  Eigen::Isometry3d Forward(const JointVector& q) const;

  // Every analytic solution (up to 8) for a flange pose in the base frame, each joint wrapped
  // into (-pi, pi], limits NOT applied. At the wrist singularity (sin q5 = 0) joint 6 is free
  // and set to `free_q6`. Solutions are verified by FK and duplicates removed.
  std::vector<JointVector> SolveFlangeInBase(const Eigen::Isometry3d& flange_in_base,
                                             double free_q6 = 0.0) const;

  // Analytic solutions for a TCP pose in the world that lie within the joint limits, each joint
  // moved by a multiple of 2 pi into the limits if needed (the representative closest to 0).
  std::vector<JointVector> Solve(const Eigen::Isometry3d& tcp_in_world) const;
  // Same for the flange pose in the world (e.g. to place a wrist camera with its own offset).
  std::vector<JointVector> SolveFlange(const Eigen::Isometry3d& flange_in_world) const;

  // The solution within limits closest to `seed` (each joint's 2 pi representative chosen to be
  // nearest the seed; then the smallest summed |dq|). Empty when the pose is not reachable.
  std::optional<JointVector> SolveNearest(const Eigen::Isometry3d& tcp_in_world,
                                          const JointVector& seed) const;
  std::optional<JointVector> SolveFlangeNearest(const Eigen::Isometry3d& flange_in_world,
                                                const JointVector& seed) const;

  bool Reachable(const Eigen::Isometry3d& tcp_in_world) const {
    return !Solve(tcp_in_world).empty();
  }

 private:
  Eigen::Isometry3d FlangeInBaseFromWorld(const Eigen::Isometry3d& flange_in_world) const;
  std::vector<JointVector> WithinLimits(const std::vector<JointVector>& raw) const;

  DhParameters dh_;
  JointLimits limits_;
  Eigen::Isometry3d base_to_world_ = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d flange_to_tcp_ = Eigen::Isometry3d::Identity();
};

// Wraps an angle into (-pi, pi].
double WrapToPi(double angle);

}  // namespace eta
