#include "sim/world/physics_world.hpp"

#include <btBulletDynamicsCommon.h>

#include <cmath>
#include <limits>
#include <string>

#include "engine/core/error.hpp"

namespace eta::sim {
namespace {

btVector3 ToBt(const Eigen::Vector3d& v) {
  return {btScalar(v.x()), btScalar(v.y()), btScalar(v.z())};
}
Eigen::Vector3d FromBt(const btVector3& v) { return {v.x(), v.y(), v.z()}; }

// Faces and edges for the separating-axis contact path (PhysicsSettings::polyhedral_contacts).
void PreparePolyhedralContacts(btPolyhedralConvexShape& shape, const PhysicsSettings& settings) {
  if (settings.polyhedral_contacts) shape.initializePolyhedralFeatures();
}

// A convex hull shape from at most `max_points` of `points` (body frame), chosen by farthest-point
// sampling from the point farthest from the origin: the separating-axis test costs faces x
// vertices per contact pair and step, which a 2000-vertex egg made 4 times slower than the rest of
// the simulation together. Deterministic: ties go to the lower index.
std::unique_ptr<btConvexHullShape> MakeHullShape(const std::vector<Eigen::Vector3d>& points,
                                                 int max_points) {
  auto shape = std::make_unique<btConvexHullShape>();
  const size_t n = points.size();
  if (max_points == 0 || n <= static_cast<size_t>(max_points)) {
    for (const auto& p : points) shape->addPoint(ToBt(p), false);
  } else {
    std::vector<double> nearest(n, std::numeric_limits<double>::infinity());
    size_t next = 0;
    for (size_t i = 1; i < n; ++i) {
      if (points[i].squaredNorm() > points[next].squaredNorm()) next = i;
    }
    for (int chosen = 0; chosen < max_points; ++chosen) {
      shape->addPoint(ToBt(points[next]), false);
      size_t farthest = 0;
      for (size_t i = 0; i < n; ++i) {
        nearest[i] = std::min(nearest[i], (points[i] - points[next]).squaredNorm());
        if (nearest[i] > nearest[farthest]) farthest = i;
      }
      next = farthest;
    }
  }
  shape->recalcLocalAabb();
  return shape;
}

btTransform ToBt(const Eigen::Isometry3d& pose) {
  const Eigen::Quaterniond q(pose.linear());
  return btTransform(
      btQuaternion(btScalar(q.x()), btScalar(q.y()), btScalar(q.z()), btScalar(q.w())),
      ToBt(pose.translation()));
}

Eigen::Isometry3d FromBt(const btTransform& t) {
  const btQuaternion q = t.getRotation();
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z()).normalized().toRotationMatrix();
  pose.translation() = FromBt(t.getOrigin());
  return pose;
}

}  // namespace

struct PhysicsWorld::Impl {
  struct Body {
    std::unique_ptr<btCollisionShape> shape;
    std::unique_ptr<btDefaultMotionState> motion;
    std::unique_ptr<btRigidBody> rigid;
    Eigen::Vector3d com_offset = Eigen::Vector3d::Zero();  // mesh frame -> body frame
    bool removed = false;
  };
  PhysicsSettings settings;
  btDefaultCollisionConfiguration configuration;
  btCollisionDispatcher dispatcher{&configuration};
  btDbvtBroadphase broadphase;
  btSequentialImpulseConstraintSolver solver;
  btDiscreteDynamicsWorld world{&dispatcher, &broadphase, &solver, &configuration};
  std::vector<Body> bodies;
  // Children of compound shapes (the compound holds raw pointers).
  std::vector<std::vector<std::unique_ptr<btCollisionShape>>> child_shapes;
  std::vector<std::unique_ptr<btSliderConstraint>> joints;
  std::vector<std::unique_ptr<btFixedConstraint>> welds;  // null once removed

  Body& Get(int index) {
    if (index < 0 || index >= static_cast<int>(bodies.size()) || bodies[index].removed) {
      Fail(ErrorKind::kInvalid, "physics world", "no body with index " + std::to_string(index));
    }
    return bodies[index];
  }

  int Add(std::unique_ptr<btCollisionShape> shape, double mass, double friction,
          const Eigen::Isometry3d& body_pose, const Eigen::Vector3d& com_offset) {
    btVector3 inertia(0, 0, 0);
    if (mass > 0.0) shape->calculateLocalInertia(btScalar(mass), inertia);
    Body body;
    body.motion = std::make_unique<btDefaultMotionState>(ToBt(body_pose));
    btRigidBody::btRigidBodyConstructionInfo info(btScalar(mass), body.motion.get(), shape.get(),
                                                  inertia);
    info.m_friction = btScalar(friction);
    info.m_rollingFriction = btScalar(0.0005);
    info.m_spinningFriction = btScalar(0.0005);
    info.m_restitution = 0.0f;
    body.rigid = std::make_unique<btRigidBody>(info);
    body.rigid->setUserIndex(static_cast<int>(bodies.size()));
    // Sleeping would make settling depend on wall-clock-free but order-sensitive heuristics;
    // disable it so every run takes identical steps.
    body.rigid->setActivationState(DISABLE_DEACTIVATION);
    body.shape = std::move(shape);
    body.com_offset = com_offset;
    world.addRigidBody(body.rigid.get());
    bodies.push_back(std::move(body));
    return static_cast<int>(bodies.size()) - 1;
  }
};

PhysicsWorld::PhysicsWorld(const PhysicsSettings& settings) : impl_(std::make_unique<Impl>()) {
  if (settings.max_hull_vertices < 0 ||
      (settings.max_hull_vertices > 0 && settings.max_hull_vertices < 4)) {
    Fail(ErrorKind::kInvalid, "physics settings",
         "max_hull_vertices must be 0 (keep all) or at least 4, got " +
             std::to_string(settings.max_hull_vertices));
  }
  impl_->settings = settings;
  impl_->world.setGravity(ToBt(settings.gravity));
  impl_->world.getSolverInfo().m_numIterations = settings.solver_iterations;
  // Deterministic solver order (no randomised constraint order).
  impl_->world.getSolverInfo().m_solverMode &= ~SOLVER_RANDMIZE_ORDER;
  impl_->world.getDispatchInfo().m_enableSatConvex = settings.polyhedral_contacts;
}

PhysicsWorld::~PhysicsWorld() {
  for (auto& joint : impl_->joints) impl_->world.removeConstraint(joint.get());
  for (auto& weld : impl_->welds) {
    if (weld) impl_->world.removeConstraint(weld.get());
  }
  for (auto& body : impl_->bodies) {
    if (!body.removed) impl_->world.removeRigidBody(body.rigid.get());
  }
}

int PhysicsWorld::AddBox(const Eigen::Vector3d& half_extents, double mass, double friction,
                         const Eigen::Isometry3d& pose) {
  if (!(half_extents.array() > 0).all() || !half_extents.allFinite()) {
    Fail(ErrorKind::kInvalid, "physics world", "box half extents must be positive and finite");
  }
  auto shape = std::make_unique<btBoxShape>(ToBt(half_extents));
  // btBoxShape keeps the margin inside its extents; the 4 cm default exceeds thin boxes (fingers,
  // the table top) and breaks their collisions.
  shape->setMargin(btScalar(impl_->settings.collision_margin_m));
  PreparePolyhedralContacts(*shape, impl_->settings);
  return impl_->Add(std::move(shape), mass, friction, pose, Eigen::Vector3d::Zero());
}

int PhysicsWorld::AddConvexMesh(const TriangleMesh& mesh, double mass, double friction,
                                const Eigen::Isometry3d& mesh_pose, const std::string& name) {
  mesh.Validate(name);
  if (!(mass > 0.0) || !std::isfinite(mass)) {
    Fail(ErrorKind::kInvalid, name,
         "mass must be positive and finite, got " + std::to_string(mass));
  }
  // The body frame is at the vertex centroid of the hull so the inertia is about the right point.
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const auto& p : mesh.positions) centroid += p.cast<double>();
  centroid /= static_cast<double>(mesh.positions.size());
  std::vector<Eigen::Vector3d> points;
  points.reserve(mesh.positions.size());
  for (const auto& p : mesh.positions) points.push_back(p.cast<double>() - centroid);
  auto shape = MakeHullShape(points, impl_->settings.max_hull_vertices);
  shape->optimizeConvexHull();
  shape->setMargin(btScalar(impl_->settings.collision_margin_m));
  PreparePolyhedralContacts(*shape, impl_->settings);
  Eigen::Isometry3d body_pose = mesh_pose;
  body_pose.translation() = mesh_pose * centroid;
  return impl_->Add(std::move(shape), mass, friction, body_pose, centroid);
}

int PhysicsWorld::AddCompound(const std::vector<std::vector<Eigen::Vector3f>>& pieces, double mass,
                              double friction, const Eigen::Isometry3d& mesh_pose,
                              const std::string& name) {
  if (pieces.empty()) Fail(ErrorKind::kInvalid, name, "no collision pieces");
  if (!(mass > 0.0) || !std::isfinite(mass)) {
    Fail(ErrorKind::kInvalid, name,
         "mass must be positive and finite, got " + std::to_string(mass));
  }
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  size_t count = 0;
  for (const auto& piece : pieces) {
    for (const auto& p : piece) {
      if (!p.allFinite())
        Fail(ErrorKind::kInvalid, name, "collision piece with a non-finite vertex");
      centroid += p.cast<double>();
      ++count;
    }
  }
  centroid /= static_cast<double>(count);
  auto compound = std::make_unique<btCompoundShape>(true, static_cast<int>(pieces.size()));
  auto& children = impl_->child_shapes.emplace_back();
  for (const auto& piece : pieces) {
    Eigen::AlignedBox3f box;
    for (const auto& p : piece) box.extend(p);
    bool is_box = piece.size() == 8;
    for (const auto& p : piece) {
      for (int axis = 0; axis < 3 && is_box; ++axis) {
        is_box = std::abs(p[axis] - box.min()[axis]) < 1e-7f ||
                 std::abs(p[axis] - box.max()[axis]) < 1e-7f;
      }
    }
    btTransform local = btTransform::getIdentity();
    if (is_box) {
      const Eigen::Vector3d half = box.sizes().cast<double>() / 2.0;
      auto shape = std::make_unique<btBoxShape>(ToBt(half));
      shape->setMargin(
          btScalar(std::min(impl_->settings.collision_margin_m, half.minCoeff() * 0.5)));
      PreparePolyhedralContacts(*shape, impl_->settings);
      local.setOrigin(ToBt(box.center().cast<double>() - centroid));
      compound->addChildShape(local, shape.get());
      children.push_back(std::move(shape));
    } else {
      std::vector<Eigen::Vector3d> points;
      points.reserve(piece.size());
      for (const auto& p : piece) points.push_back(p.cast<double>() - centroid);
      auto shape = MakeHullShape(points, impl_->settings.max_hull_vertices);
      shape->setMargin(btScalar(impl_->settings.collision_margin_m));
      PreparePolyhedralContacts(*shape, impl_->settings);
      compound->addChildShape(local, shape.get());
      children.push_back(std::move(shape));
    }
  }
  Eigen::Isometry3d body_pose = mesh_pose;
  body_pose.translation() = mesh_pose * centroid;
  return impl_->Add(std::move(compound), mass, friction, body_pose, centroid);
}

void PhysicsWorld::SetKinematic(int index, bool kinematic) {
  btRigidBody* rigid = impl_->Get(index).rigid.get();
  int flags = rigid->getCollisionFlags();
  if (kinematic) {
    flags |= btCollisionObject::CF_KINEMATIC_OBJECT;
  } else {
    flags &= ~btCollisionObject::CF_KINEMATIC_OBJECT;
  }
  rigid->setCollisionFlags(flags);
  rigid->setActivationState(DISABLE_DEACTIVATION);
}

void PhysicsWorld::RemoveBody(int index) {
  auto& body = impl_->Get(index);
  impl_->world.removeRigidBody(body.rigid.get());
  body.removed = true;
}

int PhysicsWorld::AddPrismaticJoint(int parent, int child, const Eigen::Isometry3d& frame_in_parent,
                                    const Eigen::Isometry3d& frame_in_child, double lower_m,
                                    double upper_m) {
  auto& a = impl_->Get(parent);
  auto& b = impl_->Get(child);
  // Bullet frames are relative to the body (centre-of-mass) frame, ours to the mesh frame.
  Eigen::Isometry3d in_a = frame_in_parent, in_b = frame_in_child;
  in_a.translation() -= a.com_offset;
  in_b.translation() -= b.com_offset;
  auto joint =
      std::make_unique<btSliderConstraint>(*a.rigid, *b.rigid, ToBt(in_a), ToBt(in_b), true);
  joint->setLowerLinLimit(btScalar(lower_m));
  joint->setUpperLinLimit(btScalar(upper_m));
  joint->setLowerAngLimit(0.0f);
  joint->setUpperAngLimit(0.0f);
  impl_->world.addConstraint(joint.get(), /*disableCollisionsBetweenLinkedBodies=*/true);
  impl_->joints.push_back(std::move(joint));
  return static_cast<int>(impl_->joints.size()) - 1;
}

void PhysicsWorld::DriveJoint(int joint, double velocity_mps, double max_force_n) {
  if (joint < 0 || joint >= static_cast<int>(impl_->joints.size())) {
    Fail(ErrorKind::kInvalid, "physics world", "no joint with index " + std::to_string(joint));
  }
  auto& slider = *impl_->joints[joint];
  slider.setPoweredLinMotor(true);
  slider.setTargetLinMotorVelocity(btScalar(velocity_mps));
  slider.setMaxLinMotorForce(btScalar(max_force_n));
}

double PhysicsWorld::JointPosition(int joint) const {
  if (joint < 0 || joint >= static_cast<int>(impl_->joints.size())) {
    Fail(ErrorKind::kInvalid, "physics world", "no joint with index " + std::to_string(joint));
  }
  auto& slider = *impl_->joints[joint];
  slider.calculateTransforms(slider.getRigidBodyA().getCenterOfMassTransform(),
                             slider.getRigidBodyB().getCenterOfMassTransform());
  return slider.getLinearPos();
}

void PhysicsWorld::SetCollisions(int index, bool enabled) {
  btRigidBody* rigid = impl_->Get(index).rigid.get();
  int flags = rigid->getCollisionFlags();
  flags = enabled ? (flags & ~btCollisionObject::CF_NO_CONTACT_RESPONSE)
                  : (flags | btCollisionObject::CF_NO_CONTACT_RESPONSE);
  rigid->setCollisionFlags(flags);
}

void PhysicsWorld::Step(int steps) {
  for (int i = 0; i < steps; ++i) {
    // maxSubSteps = 0: exactly one step of the given length, no interpolation, no accumulator.
    impl_->world.stepSimulation(btScalar(impl_->settings.time_step_s), 0);
    time_s_ += impl_->settings.time_step_s;
  }
}

int PhysicsWorld::Settle(int max_steps, double linear_tolerance, double angular_tolerance) {
  int quiet = 0;
  for (int step = 1; step <= max_steps; ++step) {
    Step();
    bool moving = false;
    for (const auto& body : impl_->bodies) {
      if (body.removed || body.rigid->getInvMass() == 0.0f) continue;
      if (body.rigid->getLinearVelocity().length() > linear_tolerance ||
          body.rigid->getAngularVelocity().length() > angular_tolerance) {
        moving = true;
        break;
      }
    }
    quiet = moving ? 0 : quiet + 1;
    if (quiet >= 60) return step;
  }
  return max_steps;
}

Eigen::Isometry3d PhysicsWorld::Pose(int index) const {
  auto& body = impl_->Get(index);
  Eigen::Isometry3d pose = FromBt(body.rigid->getWorldTransform());
  pose.translation() -= pose.linear() * body.com_offset;
  return pose;
}

void PhysicsWorld::SetPose(int index, const Eigen::Isometry3d& mesh_pose) {
  auto& body = impl_->Get(index);
  Eigen::Isometry3d body_pose = mesh_pose;
  body_pose.translation() = mesh_pose * body.com_offset;
  const btTransform t = ToBt(body_pose);
  body.rigid->setWorldTransform(t);
  body.motion->setWorldTransform(t);
  // A teleport, not a motion: Bullet derives a kinematic body's velocity for the next step from
  // its interpolation transform, so a stale one would launch the palm from its previous pose at
  // metres per second, and the finger joints would drag the fingers through the object.
  body.rigid->setInterpolationWorldTransform(t);
  body.rigid->setInterpolationLinearVelocity(btVector3(0, 0, 0));
  body.rigid->setInterpolationAngularVelocity(btVector3(0, 0, 0));
  body.rigid->setLinearVelocity(btVector3(0, 0, 0));
  body.rigid->setAngularVelocity(btVector3(0, 0, 0));
  body.rigid->activate(true);
}

void PhysicsWorld::MoveKinematic(int index, const Eigen::Isometry3d& mesh_pose) {
  auto& body = impl_->Get(index);
  if (!body.rigid->isKinematicObject()) {
    Fail(ErrorKind::kInvalid, "physics world", "MoveKinematic on a body that is not kinematic");
  }
  Eigen::Isometry3d body_pose = mesh_pose;
  body_pose.translation() = mesh_pose * body.com_offset;
  body.motion->setWorldTransform(ToBt(body_pose));
}

BodyState PhysicsWorld::State(int index) const {
  auto& body = impl_->Get(index);
  return {FromBt(body.rigid->getLinearVelocity()), FromBt(body.rigid->getAngularVelocity())};
}

Eigen::Vector3d PhysicsWorld::CentreOfMassOffset(int index) const {
  return impl_->Get(index).com_offset;
}

bool PhysicsWorld::IsDynamic(int index) const {
  auto& body = impl_->Get(index);
  return body.rigid->getInvMass() > 0.0f && !body.rigid->isKinematicObject();
}

double PhysicsWorld::time_step_s() const { return impl_->settings.time_step_s; }

int PhysicsWorld::body_count() const { return static_cast<int>(impl_->bodies.size()); }

std::vector<int> PhysicsWorld::Contacts(int index) const {
  const btRigidBody* target = impl_->Get(index).rigid.get();
  std::vector<int> touching;
  const int manifolds = impl_->dispatcher.getNumManifolds();
  for (int m = 0; m < manifolds; ++m) {
    const btPersistentManifold* manifold = impl_->dispatcher.getManifoldByIndexInternal(m);
    bool in_contact = false;
    for (int c = 0; c < manifold->getNumContacts(); ++c) {
      if (manifold->getContactPoint(c).getDistance() <= btScalar(0.002)) in_contact = true;
    }
    if (!in_contact) continue;
    const auto* a = manifold->getBody0();
    const auto* b = manifold->getBody1();
    if (a == target) touching.push_back(b->getUserIndex());
    if (b == target) touching.push_back(a->getUserIndex());
  }
  return touching;
}

std::vector<PhysicsWorld::ContactPoint> PhysicsWorld::ContactPoints(int a, int b) const {
  const btRigidBody* body_a = impl_->Get(a).rigid.get();
  const btRigidBody* body_b = impl_->Get(b).rigid.get();
  std::vector<ContactPoint> points;
  const int manifolds = impl_->dispatcher.getNumManifolds();
  for (int m = 0; m < manifolds; ++m) {
    const btPersistentManifold* manifold = impl_->dispatcher.getManifoldByIndexInternal(m);
    const bool forward = manifold->getBody0() == body_a && manifold->getBody1() == body_b;
    const bool reverse = manifold->getBody0() == body_b && manifold->getBody1() == body_a;
    if (!forward && !reverse) continue;
    for (int c = 0; c < manifold->getNumContacts(); ++c) {
      const btManifoldPoint& point = manifold->getContactPoint(c);
      if (point.getDistance() > btScalar(0.002)) continue;
      // Bullet's normal is on body 1, pointing from body 1 towards body 0.
      const Eigen::Vector3d normal = FromBt(point.m_normalWorldOnB);
      points.push_back({FromBt(forward ? point.getPositionWorldOnA() : point.getPositionWorldOnB()),
                        forward ? normal : Eigen::Vector3d(-normal)});
    }
  }
  return points;
}

int PhysicsWorld::AddWeld(int a, int b, double breaking_impulse) {
  btRigidBody& body_a = *impl_->Get(a).rigid;
  btRigidBody& body_b = *impl_->Get(b).rigid;
  // Frames: the weld point is body b's origin, expressed in both bodies.
  const btTransform b_in_a = body_a.getWorldTransform().inverse() * body_b.getWorldTransform();
  auto weld =
      std::make_unique<btFixedConstraint>(body_a, body_b, b_in_a, btTransform::getIdentity());
  weld->setBreakingImpulseThreshold(btScalar(breaking_impulse));
  impl_->world.addConstraint(weld.get(), true);
  impl_->welds.push_back(std::move(weld));
  return static_cast<int>(impl_->welds.size()) - 1;
}

bool PhysicsWorld::WeldIntact(int weld) const {
  if (weld < 0 || weld >= static_cast<int>(impl_->welds.size()) || !impl_->welds[weld])
    return false;
  return impl_->welds[weld]->isEnabled();
}

void PhysicsWorld::RemoveWeld(int weld) {
  if (weld < 0 || weld >= static_cast<int>(impl_->welds.size()) || !impl_->welds[weld]) return;
  impl_->world.removeConstraint(impl_->welds[weld].get());
  impl_->welds[weld].reset();
}

}  // namespace eta::sim
