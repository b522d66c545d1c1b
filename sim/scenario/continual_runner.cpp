#include "sim/scenario/continual_runner.hpp"

#include "engine/loop/session_step.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>

#include "engine/assess/reachability.hpp"
#include "engine/core/error.hpp"
#include "engine/eval/rectangle_metric.hpp"
#include "engine/explore/viewpoints.hpp"
#include "engine/perception/instance_segmenter.hpp"
#include "sim/truth/scenario_truth.hpp"

namespace eta::sim {
namespace {

using Clock = std::chrono::steady_clock;
double Ms(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

nlohmann::json Finite(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

StepData ToStepData(const StepRecord& step, const std::string& object, int object_index) {
  StepData data = SessionStepData(step, object);
  data.meta["object_index"] = object_index;
  data.summary["object"] = object_index;
  return data;
}

// The detector's top-1 on a view: the candidate the network ranked first.
const CandidateRecord* TopCandidate(const ViewDecision& decision) {
  for (const auto& c : decision.candidates) {
    if (c.index == 0) return &c;
  }
  return nullptr;
}

}  // namespace

uint64_t ObjectSeed(uint64_t seed, int index) {
  return seed * 1000003ull + static_cast<uint64_t>(index);
}

nlohmann::json ToJson(const ContinualSettings& s) {
  return {{"domain", ToString(s.domain)},
          {"seed", s.seed},
          {"loop", ToJson(s.loop)},
          {"use_knowledge", s.use_knowledge},
          {"novelty_threshold", s.novelty_threshold},
          {"opnet",
           {{"hidden", s.opnet.hidden},
            {"learning_rate", s.opnet.learning_rate},
            {"steps", s.opnet.steps}}},
          {"adapt", ToJson(s.adapt)},
          {"evaluate", s.evaluate},
          {"truth_max_checked", s.truth_max_checked},
          {"truth_max_kept", s.truth_max_kept},
          {"position_jitter_m", s.position_jitter_m},
          {"gripper_max_opening_m", s.gripper_max_opening_m}};
}

nlohmann::json ToJson(const ObjectResult& r) {
  nlohmann::json retrieval = {{"queried", r.retrieval.queried},
                              {"matched", r.retrieval.matched},
                              {"entry", r.retrieval.entry},
                              {"entry_object", r.retrieval.entry_object},
                              {"entry_category", r.retrieval.entry_category},
                              {"similarity", Finite(r.retrieval.similarity)},
                              {"predicted_group", r.retrieval.predicted_group},
                              {"probabilities", r.retrieval.probabilities}};
  const auto& t = r.timings;
  return {{"index", r.index},
          {"object", r.object},
          {"category", r.category},
          {"seed", r.seed},
          {"steps", r.summary.views_visited},
          {"ee", r.summary.ee()},
          {"decided_grasp", r.summary.decided_grasp},
          {"success", r.summary.grasp_success},
          {"rect_correct", r.rect_correct},
          {"first_view_correct", r.first_view_correct},
          {"truth_grasps", r.truth_grasps},
          {"grasp_view", r.summary.grasp_view},
          {"grasp_group", r.summary.grasp_group},
          {"best_group", r.summary.best_group},
          {"grasp_score", Finite(r.summary.grasp_score)},
          {"retrieval", retrieval},
          {"adapt", ToJson(r.adapt)},
          {"pool_added", r.pool_added},
          {"l_act", Finite(r.l_act)},
          {"l_know", Finite(r.l_know)},
          {"loss_total", Finite(r.loss_total())},
          {"episode", ToJson(r.summary)},
          {"timings_ms",
           {{"scene", t.scene_ms},
            {"encode", t.encode_ms},
            {"retrieve", t.retrieve_ms},
            {"explore", t.explore_ms},
            {"truth", t.truth_ms},
            {"adapt", t.adapt_ms},
            {"knowledge", t.knowledge_ms},
            {"total", t.total_ms}}}};
}

cv::Mat CaptureFirstView(Robot& robot, const std::vector<Viewpoint>& viewpoints) {
  for (const auto& viewpoint : viewpoints) {
    if (robot.MoveCameraTo(viewpoint.pose).ok) return robot.camera().Capture().rgb;
  }
  return {};
}

ContinualRunner::ContinualRunner(const ObjectCatalogue& catalogue, MeshLibrary& meshes,
                                 GraspDetector detector, std::optional<ImageEncoder> encoder,
                                 ContinualSettings settings)
    : catalogue_(catalogue),
      meshes_(meshes),
      detector_(std::move(detector)),
      settings_(std::move(settings)) {
  settings_.loop.assess.Validate();
  if (settings_.use_knowledge) {
    if (!encoder)
      Fail(ErrorKind::kInvalid, "continual runner",
           "knowledge is enabled but no encoder was given");
    knowledge_ = std::make_unique<KnowledgeModule>(
        std::move(*encoder), settings_.loop.viewpoints.observation_groups,
        settings_.novelty_threshold, settings_.opnet, settings_.seed);
  }
}

ContinualRunner::~ContinualRunner() = default;

void ContinualRunner::AttachSession(SessionWriter* session) {
  session_ = session;
  if (!session_) return;
  nlohmann::json settings = ToJson(settings_);
  session_->SetSettings(settings);
  nlohmann::json models = {{"gnet", detector_.network().info().origin},
                           {"gnet_training", detector_.network().info().training_data}};
  if (knowledge_)
    models["encoder"] =
        knowledge_->encoder().info().origin + " " + knowledge_->encoder().info().training;
  session_->SetModels(models);
}

void ContinualRunner::SetReplaySamples(std::vector<TrainingSample> samples) {
  replay_ = std::move(samples);
}

std::vector<ObjectResult> ContinualRunner::Run(
    const std::vector<std::string>& objects,
    const std::function<void(const ObjectResult&)>& on_object) {
  std::vector<ObjectResult> out;
  for (const auto& name : objects) {
    out.push_back(RunObject(name));
    if (on_object) on_object(out.back());
  }
  return out;
}

ObjectResult ContinualRunner::RunObject(const std::string& object_name) {
  const auto t_start = Clock::now();
  ObjectResult result;
  result.index = static_cast<int>(results_.size());
  result.seed = ObjectSeed(settings_.seed, result.index);

  ScenarioSettings scene_settings;
  scene_settings.domain = settings_.domain;
  scene_settings.object = object_name;
  scene_settings.seed = result.seed;
  scene_settings.position_jitter_m = settings_.position_jitter_m;
  scene_settings.gripper_max_opening_m = settings_.gripper_max_opening_m;
  Scenario scenario(catalogue_, meshes_, scene_settings);
  result.object = scenario.object().name;
  result.category = scenario.object().category;
  const Eigen::Isometry3d object_pose = scenario.scene().ObjectPose(scenario.object_id());
  const Eigen::Vector3d centre = scenario.ObjectCentre();
  auto t_scene = Clock::now();
  result.timings.scene_ms = Ms(t_start, t_scene);

  LoopSettings loop_settings = settings_.loop;
  loop_settings.seed = result.seed;
  loop_settings.assess.embodied.gripper_max_opening_m = scenario.robot().max_opening_m();

  // Knowledge: encode the first viewpoint's image, retrieve, predict the start group.
  std::vector<float> embedding;
  if (settings_.use_knowledge) {
    loop_settings.strategy = StartStrategy::kKnowledge;
    const auto t0 = Clock::now();
    const cv::Mat first_rgb =
        CaptureFirstView(scenario.robot(), MakeViewpoints(loop_settings.viewpoints, centre));
    const auto t1 = Clock::now();
    if (!first_rgb.empty()) {
      result.retrieval = knowledge_->Retrieve(first_rgb, embedding);
      result.timings.encode_ms = result.retrieval.encode_ms;
      result.timings.retrieve_ms = result.retrieval.retrieve_ms;
    }
    result.timings.scene_ms += Ms(t0, t1);  // the move to t_1 and its capture
    scenario.robot().Home();
  }

  // Exploration with GNet frozen.
  const auto t_explore = Clock::now();
  InstanceMaskSegmenter segmenter(static_cast<int32_t>(scenario.object_id()));
  auto reachability = std::make_shared<IkReachability>(scenario.robot().arm());
  ExplorationLoop loop(scenario.robot(), detector_, segmenter, reachability, loop_settings);
  loop.BeginObject(result.object, result.category, centre, result.retrieval.predicted_group);
  std::vector<StepRecord> steps;
  while (!loop.done()) {
    steps.push_back(loop.Step());
    if (session_ && !steps.back().frame.rgb.empty()) {
      session_->AppendStep(ToStepData(steps.back(), result.object, result.index));
    }
  }
  result.summary = loop.summary();
  result.timings.explore_ms = Ms(t_explore, Clock::now());

  // Evaluation only: physics-checked antipodal ground truth, projected into the views.
  if (settings_.evaluate) {
    const auto t0 = Clock::now();
    const auto truth = ScenarioTruthGrasps(scenario, result.seed, object_pose,
                                           {settings_.truth_max_checked, settings_.truth_max_kept});
    result.truth_grasps = static_cast<int>(truth.size());
    for (const StepRecord& step : steps) {
      if (step.kind != StepKind::kView || step.frame.rgb.empty()) continue;
      // GNet's top-1 on the first captured view, before anything adapted.
      if (const CandidateRecord* top = TopCandidate(step.decision)) {
        result.first_view_correct =
            MatchGrasp(top->grasp,
                       ProjectTruthGrasps(truth, step.frame.intrinsics, step.frame.pose))
                .correct;
      }
      break;
    }
    result.rect_correct = DecidedGraspMatchesTruth(truth, steps);
    result.timings.truth_ms = Ms(t0, Clock::now());
  }

  // Test-time adaptation of GNet on the episode's pseudo-labels.
  if (settings_.adapt.enabled) {
    AdaptSettings adapt = settings_.adapt;
    adapt.seed = result.seed;
    result.adapt = AdaptOnEpisode(detector_.network(), steps, replay_, adapt);
    result.l_act = KeptLoss(result.adapt);
    result.timings.adapt_ms = result.adapt.ms;
    if (session_ && result.adapt.attempted && !result.adapt.rolled_back) {
      char name[96];
      std::snprintf(name, sizeof(name), "models/gnet_after_%03d_%s.pt", result.index,
                    result.object.c_str());
      session_->WriteAuxFile(name, GnetCheckpointBytes(detector_.network()));
    }
  } else {
    result.adapt.note = "adaptation disabled";
  }

  // Knowledge update: (f_I, best group) into the pool, OPNet trained on the whole pool.
  if (settings_.use_knowledge && !embedding.empty() && result.summary.decided_grasp &&
      result.summary.best_group >= 0) {
    const auto t0 = Clock::now();
    KnowledgeEntry entry;
    entry.embedding = embedding;
    entry.best_group = result.summary.best_group;
    entry.object = result.object;
    entry.category = result.category;
    entry.provenance = "run seed " + std::to_string(settings_.seed) + ", object " +
                       std::to_string(result.index) + " (" +
                       std::string(ToString(settings_.domain)) + " domain)";
    result.l_know = knowledge_->Learn(std::move(entry));
    result.pool_added = true;
    result.timings.knowledge_ms = Ms(t0, Clock::now());
    if (session_) {
      session_->WriteAuxFile("knowledge/pool.etapool", knowledge_->pool().Serialize());
      session_->WriteAuxFile("knowledge/opnet.pt", knowledge_->opnet().SerializeToBytes());
    }
  }
  result.timings.total_ms = Ms(t_start, Clock::now());
  results_.push_back(result);
  if (session_) {
    nlohmann::json objects = nlohmann::json::array();
    for (const auto& r : results_) objects.push_back(ToJson(r));
    session_->SetObjects(objects);
  }
  return result;
}

}  // namespace eta::sim
