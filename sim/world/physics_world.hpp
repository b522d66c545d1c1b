#pragma once
// The Bullet world: fixed time step, single-threaded, so the same sequence of calls gives the same
// poses bit for bit. Bodies are convex hulls of their meshes (or boxes); the body frame sits at the
// hull's centroid, and `Pose()` reports the pose of the *mesh* frame so renderers need no offsets.
#include <Eigen/Geometry>
#include <memory>
#include <vector>

#include "sim/assets/mesh.hpp"

namespace eta::sim {

struct PhysicsSettings {
  double time_step_s = 1.0 / 240.0;
  Eigen::Vector3d gravity{0.0, 0.0, -9.81};
  int solver_iterations = 50;
  double collision_margin_m = 0.001;  // Bullet's default 4 cm would float small objects visibly
  // Separating-axis tests with face clipping between convex polyhedra (boxes, hulls). Bullet's
  // default GJK path let a closing finger box sink 17 mm into a 44 mm egg hull before reporting
  // any contact, and then squirted the egg out sideways: 0 of its best 6 grasps held; 4 of 6 with
  // this, 6 of 6 with SimRobot's chatter-tolerant stall test as well.
  bool polyhedral_contacts = true;
  // Collision hulls keep at most this many vertices (farthest-point sampling; 0 = all): the
  // separating-axis test costs faces x vertices per pair and step. Cross-domain baseline over 6
  // objects: 50 s with all vertices, 19 s with 96, 16 s on the GJK path; 64 held fewer egg grasps.
  // A hull needs at least 4 points, so 1-3 are refused.
  int max_hull_vertices = 96;
};

struct BodyState {
  Eigen::Vector3d linear_velocity = Eigen::Vector3d::Zero();
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();
};

class PhysicsWorld {
 public:
  explicit PhysicsWorld(const PhysicsSettings& settings = {});
  ~PhysicsWorld();
  PhysicsWorld(const PhysicsWorld&) = delete;
  PhysicsWorld& operator=(const PhysicsWorld&) = delete;

  // Static (mass 0) or dynamic box, pose of its centre.
  int AddBox(const Eigen::Vector3d& half_extents, double mass, double friction,
             const Eigen::Isometry3d& pose);
  // A dynamic convex hull of the mesh; `mesh_pose` places the mesh frame in the world.
  int AddConvexMesh(const TriangleMesh& mesh, double mass, double friction,
                    const Eigen::Isometry3d& mesh_pose, const std::string& name = "mesh");
  // A dynamic body made of convex pieces (vertices in the mesh frame, see convex_decomposition),
  // for non-convex objects.
  int AddCompound(const std::vector<std::vector<Eigen::Vector3f>>& pieces, double mass,
                  double friction, const Eigen::Isometry3d& mesh_pose,
                  const std::string& name = "compound");
  // Kinematic bodies are moved by SetPose only (fingers, a pushed probe); they push dynamics.
  void SetKinematic(int body, bool kinematic);
  void RemoveBody(int body);

  // A prismatic joint between two bodies sliding along the x axis of `frame_in_parent` (parent
  // body frame, i.e. mesh frame for boxes). Position limits in metres. Linked bodies do not
  // collide.
  int AddPrismaticJoint(int parent, int child, const Eigen::Isometry3d& frame_in_parent,
                        const Eigen::Isometry3d& frame_in_child, double lower_m, double upper_m);
  // Velocity motor with a force limit: the joint moves at `velocity_mps` unless that takes more
  // than `max_force_n` (a force-limited gripper finger).
  void DriveJoint(int joint, double velocity_mps, double max_force_n);
  double JointPosition(int joint) const;
  // Body-level collision switch (e.g. fingers parked away from the scene).
  void SetCollisions(int body, bool enabled);

  void Step(int steps = 1);
  // Steps until every dynamic body has been slower than the thresholds for 60 consecutive steps,
  // or `max_steps` passed. Returns the steps taken.
  int Settle(int max_steps = 2400, double linear_tolerance = 1e-3, double angular_tolerance = 1e-2);

  Eigen::Isometry3d Pose(int body) const;  // mesh frame (or box centre) in the world
  // Teleports: pose set, velocities zeroed.
  void SetPose(int body, const Eigen::Isometry3d& pose);
  // Drives a kinematic body to `pose` by the next step: Bullet derives its velocity from the
  // motion, so contacts and joints see a moving body, not a teleport.
  void MoveKinematic(int body, const Eigen::Isometry3d& pose);
  BodyState State(int body) const;
  Eigen::Vector3d CentreOfMassOffset(int body) const;  // mesh frame -> body (hull centroid)
  bool IsDynamic(int body) const;
  int body_count() const;
  double time_s() const { return time_s_; }
  double time_step_s() const;
  // Which bodies touch `body` now (after the last step).
  std::vector<int> Contacts(int body) const;
  struct ContactPoint {
    Eigen::Vector3d position;  // world, on `a`
    Eigen::Vector3d normal;    // world, unit, pointing from b towards a
  };
  // Contact points between two bodies after the last step.
  std::vector<ContactPoint> ContactPoints(int a, int b) const;
  // A rigid weld between two bodies at their current relative pose that breaks when holding them
  // together takes an impulse above `breaking_impulse` (N s) in one step.
  int AddWeld(int a, int b, double breaking_impulse);
  bool WeldIntact(int weld) const;
  void RemoveWeld(int weld);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  double time_s_ = 0.0;
};

}  // namespace eta::sim
