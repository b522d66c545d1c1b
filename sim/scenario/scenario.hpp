#pragma once
// A tabletop scenario: one catalogue object on the table, the simulated robot beside it, and the
// domain's look. The source domain is Cornell-like (plain light surface, clean depth); the target
// domain has a textured table, varied lighting and object pose, and D435-like depth noise. All of
// it is drawn from one seed.
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "sim/assets/catalogue.hpp"
#include "sim/robot/sim_robot.hpp"
#include "sim/world/convex_decomposition.hpp"
#include "sim/world/scene.hpp"

namespace eta::sim {

enum class Domain { kSource, kTarget };
std::string_view ToString(Domain domain);
// "source" | "target" (also "cross-domain" target); throws Error(kInvalid) otherwise.
Domain ParseDomain(std::string_view text);

// What a scene needs of a catalogue object: its render mesh and its collision pieces.
struct LoadedObject {
  std::shared_ptr<const TriangleMesh> mesh;
  std::shared_ptr<const std::vector<ConvexPiece>> collision;
};

// Loads each catalogue mesh once (scaled to metres), decomposes it into convex pieces once, and
// shares both between scenes. Thread-safe.
class MeshLibrary {
 public:
  LoadedObject Get(const ObjectEntry& entry);
  // The ObjectSpec a scene takes for this entry.
  ObjectSpec Spec(const ObjectEntry& entry);

 private:
  std::mutex mutex_;
  std::map<std::string, LoadedObject> objects_;
};

struct ScenarioSettings {
  Domain domain = Domain::kTarget;
  std::string object = "adhesive_tape";
  uint64_t seed = 0;
  double position_jitter_m = 0.02;  // object placement around the table centre
  double gripper_max_opening_m = 0.085;
  double finger_depth_m = 0.015;  // the gripper's insertion below the seen surface
};

class Scenario {
 public:
  Scenario(const ObjectCatalogue& catalogue, MeshLibrary& meshes, const ScenarioSettings& settings);

  SimScene& scene() { return *scene_; }
  const SimScene& scene() const { return *scene_; }
  SimRobot& robot() { return *robot_; }
  const SimRobot& robot() const { return *robot_; }
  const ObjectEntry& object() const { return object_; }
  uint32_t object_id() const { return object_id_; }
  const ScenarioSettings& settings() const { return settings_; }
  // Centre of the object's bounding box now, where the viewpoints look.
  Eigen::Vector3d ObjectCentre() const;
  // Scene + robot, for overview renders.
  std::vector<Drawable> Drawables() const;

 private:
  ScenarioSettings settings_;
  ObjectEntry object_;
  std::unique_ptr<SimScene> scene_;
  std::unique_ptr<SimRobot> robot_;
  uint32_t object_id_ = 0;
};

}  // namespace eta::sim
