#include "engine/kinematics/arm.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include "engine/core/error.hpp"

namespace eta {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kTwoPi = 2.0 * std::numbers::pi;
// acos/asin arguments this far beyond +-1 are rounding, not an unreachable pose.
constexpr double kTrigSlack = 1e-10;
// |sin q5| below this is the wrist singularity: joints 4 and 6 are coaxial, q6 is free.
constexpr double kWristSingular = 1e-10;
// Analytic solutions are kept only when FK reproduces the target this well.
constexpr double kVerifyPosition = 1e-7;
constexpr double kVerifyRotation = 1e-7;

Eigen::Isometry3d DhTransform(double theta, double d, double a, double alpha) {
  const double ct = std::cos(theta), st = std::sin(theta);
  const double ca = std::cos(alpha), sa = std::sin(alpha);
  Eigen::Matrix4d m;
  m << ct, -st * ca, st * sa, a * ct,  //
      st, ct * ca, -ct * sa, a * st,   //
      0.0, sa, ca, d,                  //
      0.0, 0.0, 0.0, 1.0;
  Eigen::Isometry3d t;
  t.matrix() = m;
  return t;
}

// acos/asin with rounding slack; empty when the argument is genuinely out of [-1, 1].
std::optional<double> SafeAcos(double x) {
  if (!std::isfinite(x) || std::abs(x) > 1.0 + kTrigSlack) return std::nullopt;
  return std::acos(std::clamp(x, -1.0, 1.0));
}
std::optional<double> SafeAsin(double x) {
  if (!std::isfinite(x) || std::abs(x) > 1.0 + kTrigSlack) return std::nullopt;
  return std::asin(std::clamp(x, -1.0, 1.0));
}

double RotationError(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle();
}

bool SameSolution(const JointVector& a, const JointVector& b) {
  for (int j = 0; j < 6; ++j) {
    if (std::abs(WrapToPi(a[j] - b[j])) > 1e-9) return false;
  }
  return true;
}

// The representative of `angle` + 2 pi k inside [lower, upper] closest to `target`.
std::optional<double> NearestRepresentative(double angle, double lower, double upper,
                                            double target) {
  // All wrap-equivalents inside the limits; keep the one closest to the target.
  const double base = target + WrapToPi(angle - target);
  std::optional<double> best;
  const double k_min = std::ceil((lower - 1e-9 - base) / kTwoPi);
  const double k_max = std::floor((upper + 1e-9 - base) / kTwoPi);
  for (double k = k_min; k <= k_max; k += 1.0) {
    const double candidate = std::clamp(base + k * kTwoPi, lower, upper);
    if (!best || std::abs(candidate - target) < std::abs(*best - target)) best = candidate;
  }
  return best;
}

}  // namespace

double WrapToPi(double angle) {
  double wrapped = std::remainder(angle, kTwoPi);  // [-pi, pi]
  if (wrapped <= -kPi) wrapped += kTwoPi;
  return wrapped;
}

DhParameters DhParameters::Ur5e() {
  DhParameters p;
  p.d = {0.1625, 0.0, 0.0, 0.1333, 0.0997, 0.0996};
  p.a = {0.0, -0.425, -0.3922, 0.0, 0.0, 0.0};
  p.alpha = {kPi / 2.0, 0.0, 0.0, kPi / 2.0, -kPi / 2.0, 0.0};
  return p;
}

JointLimits JointLimits::Ur5eDefault() {
  JointLimits l;
  l.upper << kTwoPi, kTwoPi, kPi, kTwoPi, kTwoPi, kTwoPi;
  l.lower = -l.upper;
  return l;
}

bool JointLimits::Contains(const JointVector& q, double tolerance) const {
  for (int j = 0; j < 6; ++j) {
    if (!(q[j] >= lower[j] - tolerance && q[j] <= upper[j] + tolerance)) return false;
  }
  return true;
}

ArmKinematics::ArmKinematics(DhParameters dh, JointLimits limits) : dh_(dh) {
  const auto near = [](double a, double b) { return std::abs(a - b) < 1e-12; };
  const bool ur_shaped = near(dh.a[0], 0) && near(dh.a[3], 0) && near(dh.a[4], 0) &&
                         near(dh.a[5], 0) && near(dh.d[1], 0) && near(dh.d[2], 0) &&
                         near(dh.alpha[0], kPi / 2) && near(dh.alpha[1], 0) &&
                         near(dh.alpha[2], 0) && near(dh.alpha[3], kPi / 2) &&
                         near(dh.alpha[4], -kPi / 2) && near(dh.alpha[5], 0);
  if (!ur_shaped) {
    Fail(ErrorKind::kInvalid, "ArmKinematics",
         "DH parameters must have the UR structure (a1=a4=a5=a6=0, d2=d3=0, "
         "alpha=[pi/2,0,0,pi/2,-pi/2,0]) for the analytic solver");
  }
  for (int i = 0; i < 6; ++i) {
    if (!std::isfinite(dh.d[i]) || !std::isfinite(dh.a[i])) {
      Fail(ErrorKind::kInvalid, "ArmKinematics", "DH lengths must be finite");
    }
  }
  if (std::abs(dh.a[1]) < 1e-9 || std::abs(dh.a[2]) < 1e-9 || std::abs(dh.d[5]) < 1e-9) {
    Fail(ErrorKind::kInvalid, "ArmKinematics", "a2, a3 and d6 must be non-zero");
  }
  set_limits(limits);
}

void ArmKinematics::set_limits(const JointLimits& limits) {
  for (int j = 0; j < 6; ++j) {
    if (!std::isfinite(limits.lower[j]) || !std::isfinite(limits.upper[j]) ||
        limits.lower[j] > limits.upper[j]) {
      Fail(ErrorKind::kInvalid, "JointLimits",
           "joint " + std::to_string(j + 1) + " needs finite limits with lower <= upper");
    }
  }
  limits_ = limits;
}

std::array<Eigen::Isometry3d, 6> ArmKinematics::FramesInBase(const JointVector& q) const {
  std::array<Eigen::Isometry3d, 6> frames;
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  for (int i = 0; i < 6; ++i) {
    t = t * DhTransform(q[i], dh_.d[i], dh_.a[i], dh_.alpha[i]);
    frames[i] = t;
  }
  return frames;
}

Eigen::Isometry3d ArmKinematics::FlangeInBase(const JointVector& q) const {
  return FramesInBase(q)[5];
}

Eigen::Isometry3d ArmKinematics::Forward(const JointVector& q) const {
  return base_to_world_ * FlangeInBase(q) * flange_to_tcp_;
}

std::vector<JointVector> ArmKinematics::SolveFlangeInBase(const Eigen::Isometry3d& target,
                                                          double free_q6) const {
  // Closed form of Hawkins, "Analytic Inverse Kinematics for the Universal Robots UR-5/UR-10
  // Arms" (2013): shoulder from the wrist-2 centre, wrist 2 from the flange position, wrist 3
  // from the orientation, then a planar 3R problem for shoulder lift, elbow and wrist 1.
  std::vector<JointVector> solutions;
  const Eigen::Matrix4d t = target.matrix();
  if (!t.allFinite()) return solutions;
  const double d1 = dh_.d[0], d4 = dh_.d[3], d5 = dh_.d[4], d6 = dh_.d[5];
  const double a2 = dh_.a[1], a3 = dh_.a[2];

  const Eigen::Vector3d p06 = t.block<3, 1>(0, 3);
  const Eigen::Vector3d p05 = p06 - d6 * t.block<3, 1>(0, 2);
  const double r05 = std::hypot(p05.x(), p05.y());
  if (r05 < 1e-12) return solutions;
  const auto phi = SafeAcos(d4 / r05);
  if (!phi) return solutions;  // wrist centre closer to the base axis than the shoulder offset
  const double psi = std::atan2(p05.y(), p05.x());

  for (int shoulder : {1, -1}) {
    const double q1 = psi + shoulder * *phi + kPi / 2.0;
    const double s1 = std::sin(q1), c1 = std::cos(q1);
    const auto q5_abs = SafeAcos((p06.x() * s1 - p06.y() * c1 - d4) / d6);
    if (!q5_abs) continue;
    for (int wrist : {1, -1}) {
      const double q5 = wrist * *q5_abs;
      const double s5 = std::sin(q5);
      double q6 = free_q6;
      if (std::abs(s5) > kWristSingular) {
        const double sign = s5 > 0 ? 1.0 : -1.0;
        // x/y axes of the base expressed in the flange frame are the first two rows of R06.
        q6 =
            std::atan2(sign * (-t(0, 1) * s1 + t(1, 1) * c1), sign * (t(0, 0) * s1 - t(1, 0) * c1));
      }
      const Eigen::Isometry3d t01 = DhTransform(q1, d1, 0.0, dh_.alpha[0]);
      const Eigen::Isometry3d t45 = DhTransform(q5, d5, 0.0, dh_.alpha[4]);
      const Eigen::Isometry3d t56 = DhTransform(q6, d6, 0.0, dh_.alpha[5]);
      const Eigen::Isometry3d t14 = t01.inverse() * target * t56.inverse() * t45.inverse();
      const Eigen::Vector3d p13 = t14 * Eigen::Vector3d(0.0, -d4, 0.0);
      const double r13_sq = p13.x() * p13.x() + p13.y() * p13.y();
      const double r13 = std::sqrt(r13_sq);
      const auto q3_abs = SafeAcos((r13_sq - a2 * a2 - a3 * a3) / (2.0 * a2 * a3));
      if (!q3_abs || r13 < 1e-12) continue;
      for (int elbow : {1, -1}) {
        const double q3 = elbow * *q3_abs;
        const auto lift = SafeAsin(a3 * std::sin(q3) / r13);
        if (!lift) continue;
        const double q2 = -std::atan2(p13.y(), -p13.x()) + *lift;
        const Eigen::Isometry3d t12 = DhTransform(q2, 0.0, a2, dh_.alpha[1]);
        const Eigen::Isometry3d t23 = DhTransform(q3, 0.0, a3, dh_.alpha[2]);
        const Eigen::Isometry3d t34 = (t12 * t23).inverse() * t14;
        const double q4 = std::atan2(t34(1, 0), t34(0, 0));

        JointVector q;
        q << WrapToPi(q1), WrapToPi(q2), WrapToPi(q3), WrapToPi(q4), WrapToPi(q5), WrapToPi(q6);
        const Eigen::Isometry3d check = FlangeInBase(q);
        if ((check.translation() - target.translation()).norm() > kVerifyPosition ||
            RotationError(check.linear(), target.linear()) > kVerifyRotation) {
          continue;
        }
        bool duplicate = false;
        for (const JointVector& s : solutions) duplicate = duplicate || SameSolution(s, q);
        if (!duplicate) solutions.push_back(q);
      }
    }
  }
  return solutions;
}

Eigen::Isometry3d ArmKinematics::FlangeInBaseFromWorld(
    const Eigen::Isometry3d& flange_in_world) const {
  return base_to_world_.inverse() * flange_in_world;
}

std::vector<JointVector> ArmKinematics::WithinLimits(const std::vector<JointVector>& raw) const {
  std::vector<JointVector> kept;
  for (const JointVector& q : raw) {
    JointVector placed;
    bool ok = true;
    for (int j = 0; j < 6 && ok; ++j) {
      const auto v = NearestRepresentative(q[j], limits_.lower[j], limits_.upper[j], 0.0);
      ok = v.has_value();
      if (ok) placed[j] = *v;
    }
    if (ok) kept.push_back(placed);
  }
  return kept;
}

std::vector<JointVector> ArmKinematics::SolveFlange(
    const Eigen::Isometry3d& flange_in_world) const {
  return WithinLimits(SolveFlangeInBase(FlangeInBaseFromWorld(flange_in_world)));
}

std::vector<JointVector> ArmKinematics::Solve(const Eigen::Isometry3d& tcp_in_world) const {
  return SolveFlange(tcp_in_world * flange_to_tcp_.inverse());
}

std::optional<JointVector> ArmKinematics::SolveFlangeNearest(
    const Eigen::Isometry3d& flange_in_world, const JointVector& seed) const {
  if (!seed.allFinite()) {
    Fail(ErrorKind::kInvalid, "ArmKinematics::SolveNearest", "seed joints must be finite");
  }
  const std::vector<JointVector> raw =
      SolveFlangeInBase(FlangeInBaseFromWorld(flange_in_world), WrapToPi(seed[5]));
  std::optional<JointVector> best;
  double best_cost = std::numeric_limits<double>::infinity();
  for (const JointVector& q : raw) {
    JointVector placed;
    bool ok = true;
    for (int j = 0; j < 6 && ok; ++j) {
      const auto v = NearestRepresentative(q[j], limits_.lower[j], limits_.upper[j], seed[j]);
      ok = v.has_value();
      if (ok) placed[j] = *v;
    }
    if (!ok) continue;
    const double cost = (placed - seed).cwiseAbs().sum();
    if (cost < best_cost) {
      best_cost = cost;
      best = placed;
    }
  }
  return best;
}

std::optional<JointVector> ArmKinematics::SolveNearest(const Eigen::Isometry3d& tcp_in_world,
                                                       const JointVector& seed) const {
  return SolveFlangeNearest(tcp_in_world * flange_to_tcp_.inverse(), seed);
}

}  // namespace eta
