#include "sim/truth/scenario_truth.hpp"

#include <algorithm>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <utility>

#include "engine/core/error.hpp"
#include "engine/core/files.hpp"
#include "engine/eval/rectangle_metric.hpp"

namespace eta::sim {
namespace {

// Bumped whenever what a kind computes changes (AnnotatorAntipodalSettings' numbers are in the
// cache key anyway; this is for changes of the code).
constexpr int kTruthAlgorithmVersion = 1;

// The sampler's settings for a kind and an object.
AntipodalSettings SamplerSettings(Scenario& scenario, uint64_t seed, TruthKind kind) {
  const ObjectSpec& spec = scenario.scene().object(scenario.object_id()).spec;
  if (kind == TruthKind::kGeometric) {
    // The cone of the pair the simulated gripper squeezes (its finger friction times the
    // object's), the opening of the gripper in use less the 10 mm ToWorldGrasp opens beyond the
    // contacts.
    AntipodalSettings s = AnnotatorAntipodalSettings(
        SimRobotSettings{}.gripper.finger_friction * spec.friction, seed);
    s.max_width_m = scenario.robot().max_opening_m() - 0.010;
    return s;
  }
  AntipodalSettings s;
  s.seed = seed;
  // Ground truth may assume slightly more friction than the object has: the physics check, not
  // the cone test, is the arbiter.
  s.friction = 1.2 * spec.friction;
  return s;
}

std::string Number(double v) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.9g", v);
  return text;
}

// Every number the sampler reads, as text (part of the cache key).
std::string Fingerprint(const AntipodalSettings& s) {
  const GripperBody& b = s.gripper;
  // Appends only: GCC 12 warns (-Wrestrict, falsely) on "," + std::string temporaries here.
  std::string text = std::to_string(s.surface_samples);
  text += ',';
  text += std::to_string(s.seed);
  text += s.horizontal_closing ? ",horizontal" : ",any-closing";
  text += s.check_finger_clearance ? ",clearance" : ",no-clearance";
  for (double v :
       {s.friction, s.min_width_m, s.max_width_m, s.max_approach_tilt_deg, s.min_centre_height_m,
        s.duplicate_distance_m, s.duplicate_angle_deg, b.finger_thickness_m, b.finger_width_m,
        b.fingertip_reach_m, b.contact_gap_m, b.table_clearance_m}) {
    text += ',';
    text += Number(v);
  }
  return text;
}

uint64_t Fnv1a(const void* data, size_t size, uint64_t hash = 0xcbf29ce484222325ull) {
  const auto* bytes = static_cast<const unsigned char*>(data);
  for (size_t i = 0; i < size; ++i) hash = (hash ^ bytes[i]) * 0x100000001b3ull;
  return hash;
}

std::string Hex(uint64_t v) {
  char text[17];
  std::snprintf(text, sizeof(text), "%016llx", static_cast<unsigned long long>(v));
  return text;
}

// The full key: names what the truth depends on. Poses are rounded to a micrometre so that the
// same placement gives the same key.
std::string CacheKey(Scenario& scenario, uint64_t seed, const Eigen::Isometry3d& pose,
                     const ScenarioTruthSettings& settings) {
  const ObjectSpec& spec = scenario.scene().object(scenario.object_id()).spec;
  const TriangleMesh& mesh = *spec.mesh;
  uint64_t mesh_hash =
      Fnv1a(mesh.positions.data(), mesh.positions.size() * sizeof(Eigen::Vector3f));
  mesh_hash = Fnv1a(mesh.indices.data(), mesh.indices.size() * sizeof(uint32_t), mesh_hash);
  std::string pose_text;
  const Eigen::Matrix<double, 3, 4> m = pose.matrix().topRows<3>();
  for (int i = 0; i < 12; ++i) {
    char text[24];
    std::snprintf(text, sizeof(text), "%s%.6f", i ? "," : "", m(i % 3, i / 3));
    pose_text += text;
  }
  return scenario.object().name + "|" + std::to_string(seed) + "|" + TruthSettingsKey(settings) +
         "|" + Fingerprint(SamplerSettings(scenario, seed, settings.kind)) + "|" + pose_text +
         "|mesh " + Hex(mesh_hash);
}

nlohmann::json ToJson(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

Eigen::Vector3d VectorFromJson(const nlohmann::json& j, const char* name) {
  const auto& a = j.at(name);
  if (!a.is_array() || a.size() != 3) Fail(ErrorKind::kParse, name, "expected 3 numbers");
  const Eigen::Vector3d v(a.at(0).get<double>(), a.at(1).get<double>(), a.at(2).get<double>());
  if (!v.allFinite()) Fail(ErrorKind::kInvalid, name, "non-finite");
  return v;
}

std::string ToFile(const std::string& key, const std::vector<TruthGrasp>& grasps) {
  nlohmann::json list = nlohmann::json::array();
  for (const auto& g : grasps) {
    list.push_back({{"centre", ToJson(g.centre)},
                    {"closing_axis", ToJson(g.closing_axis)},
                    {"approach", ToJson(g.approach)},
                    {"width_m", g.width_m},
                    {"quality", g.quality},
                    {"checked", g.checked},
                    {"held", g.held}});
  }
  return nlohmann::json{{"version", TruthCache::kFileVersion}, {"key", key}, {"grasps", list}}
      .dump();
}

// Throws (Error or nlohmann's exceptions) on anything but a file of this version for `key`.
std::vector<TruthGrasp> FromFile(const std::string& text, const std::string& key) {
  const nlohmann::json j = nlohmann::json::parse(text);
  const int version = j.at("version").get<int>();
  if (version != TruthCache::kFileVersion) {
    Fail(
        ErrorKind::kUnsupported, "version",
        "is " + std::to_string(version) + ", expected " + std::to_string(TruthCache::kFileVersion));
  }
  if (j.at("key").get<std::string>() != key) {
    Fail(ErrorKind::kInvalid, "key", "describes another object, placement or setting");
  }
  std::vector<TruthGrasp> grasps;
  for (const auto& g : j.at("grasps")) {
    TruthGrasp t;
    t.centre = VectorFromJson(g, "centre");
    t.closing_axis = VectorFromJson(g, "closing_axis");
    t.approach = VectorFromJson(g, "approach");
    t.width_m = g.at("width_m").get<double>();
    t.quality = g.at("quality").get<double>();
    t.checked = g.at("checked").get<bool>();
    t.held = g.at("held").get<bool>();
    grasps.push_back(t);
  }
  return grasps;
}

}  // namespace

std::string_view ToString(TruthKind kind) {
  switch (kind) {
    case TruthKind::kGeometric:
      return "geometric";
    case TruthKind::kChecked:
      return "checked";
  }
  return "geometric";
}

TruthKind ParseTruthKind(std::string_view text) {
  if (text == "geometric") return TruthKind::kGeometric;
  if (text == "checked") return TruthKind::kChecked;
  Fail(ErrorKind::kInvalid, "truth kind",
       "expected \"geometric\" or \"checked\", got \"" + std::string(text) + "\"");
}

std::string TruthSettingsKey(const ScenarioTruthSettings& s) {
  std::string key = std::string(ToString(s.kind)) + "/kept" + std::to_string(s.max_kept);
  if (s.kind == TruthKind::kChecked) key += "/checked" + std::to_string(s.max_checked);
  return key + "/v" + std::to_string(kTruthAlgorithmVersion);
}

std::vector<TruthGrasp> ScenarioTruthGrasps(Scenario& scenario, uint64_t seed,
                                            const ScenarioTruthSettings& settings) {
  return ScenarioTruthGrasps(scenario, seed, scenario.scene().ObjectPose(scenario.object_id()),
                             settings);
}

std::vector<TruthGrasp> ScenarioTruthGrasps(Scenario& scenario, uint64_t seed,
                                            const Eigen::Isometry3d& pose,
                                            const ScenarioTruthSettings& settings) {
  const auto& object = scenario.scene().object(scenario.object_id());
  const AntipodalSettings sampler = SamplerSettings(scenario, seed, settings.kind);
  auto candidates = SampleAntipodalGrasps(*object.spec.mesh, pose, sampler);
  if (settings.kind == TruthKind::kGeometric) {
    if (candidates.size() > static_cast<size_t>(std::max(0, settings.max_kept))) {
      candidates.resize(static_cast<size_t>(std::max(0, settings.max_kept)));
    }
    return candidates;
  }
  return CheckGraspsInPhysics(candidates, object.spec, pose, scenario.scene().table(),
                              SimRobotSettings{}, settings.max_checked, settings.max_kept);
}

TruthCache::TruthCache(std::filesystem::path directory) : directory_(std::move(directory)) {}

int TruthCache::computed() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return computed_;
}

std::vector<TruthGrasp> TruthCache::Get(Scenario& scenario, uint64_t seed,
                                        const Eigen::Isometry3d& object_pose,
                                        const ScenarioTruthSettings& settings) {
  const std::string key = CacheKey(scenario, seed, object_pose, settings);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (const auto it = memory_.find(key); it != memory_.end()) return it->second;
  }
  std::filesystem::path file;
  if (!directory_.empty()) {
    const uint64_t hash = Fnv1a(key.data(), key.size());
    file = directory_ /
           (scenario.object().name + "_" + std::to_string(seed) + "_" + Hex(hash) + ".json");
    std::error_code ec;
    if (std::filesystem::exists(file, ec)) {
      try {
        auto grasps = FromFile(ReadFile(file), key);
        std::lock_guard<std::mutex> lock(mutex_);
        memory_[key] = grasps;
        return grasps;
      } catch (const std::exception& e) {
        std::fprintf(stderr, "warning: truth cache %s: %s; recomputing\n", file.c_str(), e.what());
      }
    }
  }
  auto grasps = ScenarioTruthGrasps(scenario, seed, object_pose, settings);
  if (!file.empty()) {
    try {
      WriteFileAtomic(file, ToFile(key, grasps));
    } catch (const std::exception& e) {
      std::fprintf(stderr, "warning: truth cache %s not written: %s\n", file.c_str(), e.what());
    }
  }
  std::lock_guard<std::mutex> lock(mutex_);
  ++computed_;
  memory_[key] = grasps;
  return grasps;
}

bool DecidedGraspMatchesTruth(const std::vector<TruthGrasp>& truth,
                              const std::vector<StepRecord>& steps) {
  for (const StepRecord& step : steps) {
    if (step.kind != StepKind::kView || step.decision.action != ViewAction::kGrasp) continue;
    const CandidateRecord* best = step.decision.best_candidate();
    if (best == nullptr) continue;
    return MatchGrasp(best->grasp,
                      ProjectTruthGrasps(truth, step.frame.intrinsics, step.frame.pose))
        .correct;
  }
  return false;
}

}  // namespace eta::sim
