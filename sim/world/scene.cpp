#include "sim/world/scene.hpp"

#include <limits>

#include "engine/core/error.hpp"

namespace eta::sim {

SimScene::SimScene(const TableSettings& table, const PhysicsSettings& physics)
    : table_(table), physics_(physics) {
  table_mesh_ = std::make_shared<TriangleMesh>(MakeBox(table.half_extents.cast<float>()));
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = Eigen::Vector3d(0.0, 0.0, -table.half_extents.z());
  physics_.AddBox(table.half_extents, 0.0, table.friction, pose);  // body 0 is the table
}

uint32_t SimScene::AddObject(const ObjectSpec& spec, double x, double y,
                             const Eigen::Matrix3d& orientation, double drop_height_m) {
  if (!spec.mesh) Fail(ErrorKind::kInvalid, "scene object " + spec.name, "has no mesh");
  // Lowest point of the rotated mesh, so the object starts just above the table.
  double lowest = std::numeric_limits<double>::infinity();
  for (const auto& p : spec.mesh->positions) {
    lowest = std::min(lowest, (orientation * p.cast<double>()).z());
  }
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = orientation;
  pose.translation() = Eigen::Vector3d(x, y, drop_height_m - lowest);
  SceneObject object;
  object.spec = spec;
  object.instance_id = static_cast<uint32_t>(objects_.size() + 1);
  object.body = spec.collision && spec.collision->size() > 1
                    ? physics_.AddCompound(*spec.collision, spec.mass_kg, spec.friction, pose, spec.name)
                    : physics_.AddConvexMesh(*spec.mesh, spec.mass_kg, spec.friction, pose, spec.name);
  objects_.push_back(object);
  return object.instance_id;
}

int SimScene::Settle(int max_steps) { return physics_.Settle(max_steps); }

const SceneObject& SimScene::object(uint32_t instance_id) const {
  if (instance_id == 0 || instance_id > objects_.size()) {
    Fail(ErrorKind::kNotFound, "scene", "no object with instance id " + std::to_string(instance_id));
  }
  return objects_[instance_id - 1];
}

Eigen::Isometry3d SimScene::ObjectPose(uint32_t instance_id) const {
  return physics_.Pose(object(instance_id).body);
}

Eigen::AlignedBox3d SimScene::ObjectBounds(uint32_t instance_id) const {
  const SceneObject& o = object(instance_id);
  const Eigen::Isometry3d pose = physics_.Pose(o.body);
  Eigen::AlignedBox3d box;
  for (const auto& p : o.spec.mesh->positions) box.extend(pose * p.cast<double>());
  return box;
}

std::vector<Drawable> SimScene::Drawables() const {
  std::vector<Drawable> items;
  items.reserve(objects_.size() + 1);
  Drawable table;
  table.mesh = table_mesh_;
  table.pose = physics_.Pose(0);
  table.colour = table_.colour;
  table.pattern = table_.pattern;
  table.pattern_scale = table_.pattern_scale;
  items.push_back(table);
  for (const auto& o : objects_) {
    Drawable d;
    d.mesh = o.spec.mesh;
    d.pose = physics_.Pose(o.body);
    d.colour = o.spec.colour;
    d.instance_id = o.instance_id;
    items.push_back(d);
  }
  return items;
}

}  // namespace eta::sim
