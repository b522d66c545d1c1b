#include "sim/scenario/scenario.hpp"

#include <numbers>
#include <random>

#include "engine/core/error.hpp"
#include "sim/assets/mesh_io.hpp"

namespace eta::sim {

std::string_view ToString(Domain domain) { return domain == Domain::kSource ? "source" : "target"; }

Domain ParseDomain(std::string_view text) {
  if (text == "source" || text == "same-domain-source") return Domain::kSource;
  if (text == "target" || text == "cross-domain") return Domain::kTarget;
  Fail(ErrorKind::kInvalid, "domain",
       "expected 'source' or 'target', got '" + std::string(text) + "'");
}

LoadedObject MeshLibrary::Get(const ObjectEntry& entry) {
  std::lock_guard<std::mutex> lock(mutex_);
  const std::string key = entry.mesh_path.string() + "@" + std::to_string(entry.scale);
  auto it = objects_.find(key);
  if (it != objects_.end()) return it->second;
  std::vector<MeshPart> parts = LoadMeshParts(entry.mesh_path);
  TriangleMesh merged;
  std::vector<TriangleMesh> part_meshes;
  for (auto& part : parts) {
    if (entry.scale != 1.0) {
      for (auto& p : part.mesh.positions) p *= static_cast<float>(entry.scale);
    }
    AppendMesh(merged, part.mesh);  // keeps a texture the parts share
    part_meshes.push_back(std::move(part.mesh));
  }
  merged.Validate(entry.mesh_path.string());
  LoadedObject loaded;
  loaded.mesh = std::make_shared<const TriangleMesh>(std::move(merged));
  loaded.collision = std::make_shared<const std::vector<ConvexPiece>>(DecomposeParts(part_meshes));
  objects_.emplace(key, loaded);
  return loaded;
}

ObjectSpec MeshLibrary::Spec(const ObjectEntry& entry) {
  const LoadedObject loaded = Get(entry);
  ObjectSpec spec;
  spec.name = entry.name;
  spec.category = entry.category;
  spec.mesh = loaded.mesh;
  spec.collision = loaded.collision;
  spec.colour =
      Eigen::Vector3f(static_cast<float>(entry.colour[0]), static_cast<float>(entry.colour[1]),
                      static_cast<float>(entry.colour[2]));
  spec.mass_kg = entry.mass;
  spec.friction = entry.friction;
  return spec;
}

Scenario::Scenario(const ObjectCatalogue& catalogue, MeshLibrary& meshes,
                   const ScenarioSettings& settings)
    : settings_(settings), object_(catalogue.Find(settings.object)) {
  std::mt19937_64 rng(settings.seed * 0x9E3779B97F4A7C15ull + 17);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  TableSettings table;
  SimRobotSettings robot;
  robot.seed = settings.seed;
  robot.gripper.max_opening_m = settings.gripper_max_opening_m;
  robot.gripper.insertion_m = settings.finger_depth_m;
  if (settings.domain == Domain::kSource) {
    // Cornell-like: a plain, light, matte surface and clean depth.
    table.pattern = SurfacePattern::kFlat;
    table.colour = {0.86f, 0.86f, 0.84f};
    robot.depth_noise.enabled = false;
  } else {
    const Eigen::Vector3f palette[] = {
        {0.55f, 0.40f, 0.27f}, {0.42f, 0.45f, 0.50f}, {0.60f, 0.52f, 0.40f}, {0.35f, 0.42f, 0.33f}};
    table.colour = palette[static_cast<int>(unit(rng) * 4) % 4];
    table.pattern = unit(rng) < 0.5 ? SurfacePattern::kChecker : SurfacePattern::kWood;
    table.pattern_scale = static_cast<float>(0.03 + 0.05 * unit(rng));
    robot.depth_noise.enabled = true;
    const double azimuth = 2 * std::numbers::pi * unit(rng);
    robot.light.direction = Eigen::Vector3f(static_cast<float>(std::cos(azimuth) * 0.5),
                                            static_cast<float>(std::sin(azimuth) * 0.5), -1.0f);
    robot.light.ambient = static_cast<float>(0.25 + 0.2 * unit(rng));
    robot.light.diffuse = static_cast<float>(0.55 + 0.25 * unit(rng));
  }
  scene_ = std::make_unique<SimScene>(table);
  const ObjectSpec spec = meshes.Spec(object_);
  const double yaw = 2 * std::numbers::pi * unit(rng);
  const double x = (2 * unit(rng) - 1) * settings.position_jitter_m;
  const double y = (2 * unit(rng) - 1) * settings.position_jitter_m;
  object_id_ = scene_->AddObject(
      spec, x, y, Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix());
  scene_->Settle();
  robot_ = std::make_unique<SimRobot>(*scene_, robot);
}

Eigen::Vector3d Scenario::ObjectCentre() const { return scene_->ObjectBounds(object_id_).center(); }

std::vector<Drawable> Scenario::Drawables() const {
  std::vector<Drawable> items = scene_->Drawables();
  const auto arm = robot_->Drawables();
  items.insert(items.end(), arm.begin(), arm.end());
  return items;
}

}  // namespace eta::sim
