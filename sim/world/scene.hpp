#pragma once
// A simulated tabletop: the table, the objects on it, their Bullet bodies and how they look.
// Context-free (no GL); sim/world/scene_renderer.hpp turns it into images.
#include <Eigen/Geometry>
#include <memory>
#include <string>
#include <vector>

#include "sim/assets/mesh.hpp"
#include "sim/render/renderer.hpp"
#include "sim/world/physics_world.hpp"

namespace eta::sim {

struct TableSettings {
  Eigen::Vector3d half_extents{0.45, 0.35, 0.02};  // the top surface is at z = 0
  Eigen::Vector3f colour{0.62f, 0.60f, 0.56f};
  SurfacePattern pattern = SurfacePattern::kFlat;
  float pattern_scale = 0.05f;
  double friction = 0.8;
};

struct ObjectSpec {
  std::string name;
  std::string category;
  std::shared_ptr<const TriangleMesh> mesh;  // object frame, metres
  Eigen::Vector3f colour{0.8f, 0.3f, 0.2f};
  double mass_kg = 0.1;
  double friction = 0.8;
  // Convex pieces for collision (sim/world/convex_decomposition); empty: the mesh's convex hull.
  std::shared_ptr<const std::vector<std::vector<Eigen::Vector3f>>> collision;
};

struct SceneObject {
  ObjectSpec spec;
  uint32_t instance_id = 0;  // 1, 2, ... in the id image
  int body = -1;             // index in the PhysicsWorld
};

// Something to draw that is not an object (robot links, markers): mesh + pose + colour.
struct Drawable {
  std::shared_ptr<const TriangleMesh> mesh;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  Eigen::Vector3f colour{0.7f, 0.7f, 0.7f};
  uint32_t instance_id = 0;
  SurfacePattern pattern = SurfacePattern::kFlat;
  float pattern_scale = 0.05f;
};

class SimScene {
 public:
  explicit SimScene(const TableSettings& table = {}, const PhysicsSettings& physics = {});

  // Places the object resting-ready on the table: its lowest point `drop_height_m` above the top,
  // at (x, y) with rotation `orientation` (applied before placing). Returns the instance id.
  uint32_t AddObject(const ObjectSpec& spec, double x, double y,
                     const Eigen::Matrix3d& orientation = Eigen::Matrix3d::Identity(),
                     double drop_height_m = 0.002);
  // Lets everything come to rest; returns simulated steps taken.
  int Settle(int max_steps = 2400);

  const std::vector<SceneObject>& objects() const { return objects_; }
  const SceneObject& object(uint32_t instance_id) const;
  Eigen::Isometry3d ObjectPose(uint32_t instance_id) const;
  // World-frame axis-aligned bounds of the object's mesh at its current pose.
  Eigen::AlignedBox3d ObjectBounds(uint32_t instance_id) const;
  const TableSettings& table() const { return table_; }
  PhysicsWorld& physics() { return physics_; }
  const PhysicsWorld& physics() const { return physics_; }

  // Table + objects, posed as they are now.
  std::vector<Drawable> Drawables() const;

 private:
  TableSettings table_;
  PhysicsWorld physics_;
  std::shared_ptr<const TriangleMesh> table_mesh_;
  std::vector<SceneObject> objects_;
};

}  // namespace eta::sim
