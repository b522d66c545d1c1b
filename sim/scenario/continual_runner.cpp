#include "sim/scenario/continual_runner.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>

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
          {"undecided_start", std::string(ToString(s.undecided_start))},
          {"opnet",
           {{"hidden", s.opnet.hidden},
            {"learning_rate", s.opnet.learning_rate},
            {"steps", s.opnet.steps}}},
          {"adapt", ToJson(s.adapt)},
          {"evaluate", s.evaluate},
          {"eval_views", ToString(s.eval_views)},
          {"truth", TruthSettingsKey(s.truth)},
          {"oracle", s.oracle},
          {"position_jitter_m", s.position_jitter_m},
          {"gripper_max_opening_m", s.gripper_max_opening_m}};
}

nlohmann::json ToJson(const ObjectEpisode& r) {
  nlohmann::json retrieval = {{"queried", r.retrieval.queried},
                              {"matched", r.retrieval.matched},
                              {"entry", r.retrieval.entry},
                              {"entry_object", r.retrieval.entry_object},
                              {"entry_category", r.retrieval.entry_category},
                              {"similarity", Finite(r.retrieval.similarity)},
                              {"predicted_group", r.retrieval.predicted_group},
                              {"probabilities", r.retrieval.probabilities}};
  nlohmann::json top = nlohmann::json::array();
  for (const RetrievalCandidate& c : r.retrieval.top)
    top.push_back({{"entry", c.entry},
                   {"object", c.object},
                   {"category", c.category},
                   {"similarity", Finite(c.similarity)},
                   {"matched", c.matched},
                   {"best_group", c.best_group},
                   {"has_gnet", c.has_gnet}});
  retrieval["top"] = top;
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
          {"truth_rectangles_t1", r.truth_rectangles_t1},
          {"correct_before", r.before.correct},
          {"correct_after", r.after.correct},
          {"eval_views", r.after.views},
          {"top1_changed", r.top1_changed},
          {"pseudo_labels", r.pseudo_labels},
          {"pseudo_labels_correct", r.pseudo_labels_correct},
          {"grasp_view", r.summary.grasp_view},
          {"grasp_group", r.summary.grasp_group},
          {"best_group", r.summary.best_group},
          {"grasp_score", Finite(r.summary.grasp_score)},
          {"retrieval", retrieval},
          {"start_network", ToJson(r.start)},
          {"adapt", ToJson(r.adapt)},
          {"consolidation", ToJson(r.consolidation)},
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
    knowledge_ = std::make_unique<KnowledgeModule>(std::move(*encoder), settings_.loop.viewpoints,
                                                   settings_.novelty_threshold, settings_.opnet,
                                                   settings_.seed);
    knowledge_->set_undecided_start(settings_.undecided_start);
  }
  if (settings_.adapt.enabled)
    memory_ = std::make_unique<AdaptationMemory>(detector_.network(), settings_.adapt);
}

std::vector<NetworkScore> ContinualRunner::ScoreEarlierObjects() {
  std::vector<NetworkScore> scores;
  if (memory_) memory_->Start(detector_.network());
  for (const Evaluation& evaluation : evaluations_)
    scores.push_back(ScoreNetwork(detector_, evaluation));
  return scores;
}

ContinualRunner::~ContinualRunner() = default;

void ContinualRunner::AttachSession(SessionWriter* session) {
  session_ = session;
  recorder_.reset();
  if (!session_) return;
  recorder_.emplace(*session_);
  nlohmann::json settings = ToJson(settings_);
  session_->SetSettings(settings);
  nlohmann::json models = {{"gnet", detector_.network().info().origin},
                           {"gnet_training", detector_.network().info().training_data}};
  if (knowledge_)
    models["encoder"] =
        knowledge_->encoder().info().origin + " " + knowledge_->encoder().info().training;
  session_->SetModels(models);
}

std::string ContinualRunner::LoadPool(const std::filesystem::path& file) {
  if (!knowledge_)
    Fail(ErrorKind::kInvalid, file.string(),
         "a knowledge pool needs knowledge on (not --no-knowledge)");
  const KnowledgePool pool = KnowledgePool::Load(file);
  pool.CheckGnetsFit(detector_.network().ExportStateDict(),
                     "the GNet (" + detector_.network().info().origin + ")");
  knowledge_->Adopt(pool, file.string());
  return pool.load_note();
}

void ContinualRunner::SetReplaySamples(std::vector<TrainingSample> samples) {
  replay_ = std::move(samples);
}

std::vector<ObjectEpisode> ContinualRunner::Run(
    const std::vector<std::string>& objects,
    const std::function<void(const ObjectEpisode&)>& on_object) {
  std::vector<ObjectEpisode> out;
  for (const auto& name : objects) {
    out.push_back(RunObject(name));
    if (on_object) on_object(out.back());
  }
  return out;
}

ObjectEpisode ContinualRunner::RunObject(const std::string& object_name) {
  const auto t_start = Clock::now();
  ObjectEpisode result;
  result.index = static_cast<int>(results_.size());
  result.seed = ObjectSeed(settings_.seed, result.index);

  ScenarioSettings scene_settings;
  scene_settings.domain = settings_.domain;
  scene_settings.object = object_name;
  scene_settings.seed = result.seed;
  scene_settings.position_jitter_m = settings_.position_jitter_m;
  scene_settings.gripper_max_opening_m = settings_.gripper_max_opening_m;
  scene_settings.finger_depth_m = settings_.loop.assess.embodied.finger_depth_m;
  Scenario scenario(catalogue_, meshes_, scene_settings);
  result.object = scenario.object().name;
  result.category = scenario.object().category;
  const Eigen::Isometry3d object_pose = scenario.scene().ObjectPose(scenario.object_id());
  result.timings.scene_ms = Ms(t_start, Clock::now());

  EpisodeSettings episode_settings{settings_.loop, settings_.adapt};
  if (settings_.use_knowledge) episode_settings.loop.strategy = StartStrategy::kKnowledge;
  EpisodeHooks hooks;
  hooks.on_step = [&](const StepRecord& step) {
    if (recorder_) recorder_->Record(step, result.object, result.index);
  };
  // Evaluation only: the truth and the evaluation views before anything moves, GNet's top-1 on
  // them before the episode.
  Evaluation evaluation;
  std::vector<TruthGrasp> truth;
  if (settings_.evaluate) {
    const auto t0 = Clock::now();
    truth = truth_cache_ ? truth_cache_->Get(scenario, result.seed, object_pose, settings_.truth)
                         : ScenarioTruthGrasps(scenario, result.seed, object_pose, settings_.truth);
    result.truth_grasps = static_cast<int>(truth.size());
    evaluation = CaptureEvaluation(
        scenario.robot(), MakeViewpoints(settings_.loop.viewpoints, scenario.ObjectCentre()), truth,
        settings_.eval_views);
    if (!evaluation.views.empty())
      result.truth_rectangles_t1 = static_cast<int>(evaluation.views.front().truth.size());
    result.timings.truth_ms = Ms(t0, Clock::now());
  }
  hooks.before_adapt = [&](const std::vector<StepRecord>& steps) {
    if (!settings_.evaluate) return;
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
    // Pseudo-label precision: the labels the adaptation would use, against the truth of their view.
    for (const PseudoLabelView& view :
         CollectPseudoLabels(steps, settings_.adapt.views, settings_.adapt.max_labels_per_view)) {
      const StepRecord* step = nullptr;
      for (const StepRecord& s : steps)
        if (s.index == view.step_index) step = &s;
      if (step == nullptr) continue;
      const auto rectangles = ProjectTruthGrasps(truth, step->frame.intrinsics, step->frame.pose);
      for (const ImageGrasp& label : view.labels) {
        ++result.pseudo_labels;
        if (MatchGrasp(label, rectangles).correct) ++result.pseudo_labels_correct;
      }
    }
  };
  if (settings_.oracle) {
    if (!settings_.evaluate)
      Fail(ErrorKind::kInvalid, "continual runner", "the oracle needs evaluate (ground truth)");
    // The views the method would adapt on, labelled with their own ground truth.
    hooks.relabel = [&](std::vector<PseudoLabelView>& views) {
      for (PseudoLabelView& view : views) {
        view.labels.clear();
        for (const GraspRectangle& rectangle :
             ProjectTruthGrasps(truth, view.intrinsics, view.pose))
          view.labels.push_back(FromRectangle(rectangle));
      }
    };
  }
  InstanceMaskSegmenter segmenter(static_cast<int32_t>(scenario.object_id()));
  Episode episode(
      scenario.robot(), detector_, segmenter,
      std::make_shared<IkReachability>(scenario.robot().arm(), scenario.robot().grasp_motion()),
      knowledge_.get(), episode_settings, hooks);
  episode.set_memory(memory_.get());
  EpisodeObject object;
  object.name = result.object;
  object.category = result.category;
  object.target = scenario.ObjectCentre();
  object.seed = result.seed;
  object.provenance = "run seed " + std::to_string(settings_.seed) + ", object " +
                      std::to_string(result.index) + " (" +
                      std::string(ToString(settings_.domain)) + " domain)";
  episode.Begin(object);
  // GNet before the episode: the network this object starts from (loaded by Begin).
  if (settings_.evaluate) result.before = ScoreNetwork(detector_, evaluation);
  while (!episode.done()) episode.Step();
  const EpisodeResult finished = episode.Finish(replay_);
  if (settings_.evaluate) {
    result.after = ScoreNetwork(detector_, evaluation);
    result.top1_changed = Top1Changed(result.before, result.after);
  }

  result.summary = finished.summary;
  result.retrieval = finished.retrieval;
  result.start = finished.start;
  result.adapt = finished.adapt;
  result.consolidation = finished.consolidation;
  result.pool_added = finished.pool_added;
  result.l_know = finished.l_know;
  result.l_act = finished.l_act;
  result.timings.scene_ms += finished.timings.first_view_ms;
  result.timings.encode_ms = finished.timings.encode_ms;
  result.timings.retrieve_ms = finished.timings.retrieve_ms;
  result.timings.explore_ms = finished.timings.explore_ms;
  result.timings.adapt_ms = finished.timings.adapt_ms;
  result.timings.knowledge_ms = finished.timings.knowledge_ms;
  if (session_) {
    if (result.adapt.attempted && !result.adapt.rolled_back) {
      char name[96];
      std::snprintf(name, sizeof(name), "models/gnet_after_%03d_%s.pt", result.index,
                    result.object.c_str());
      session_->WriteAuxFile(name, GnetCheckpointBytes(detector_.network()));
    }
    if (result.pool_added) {
      session_->WriteAuxFile("knowledge/pool.etapool", knowledge_->pool().Serialize());
      session_->WriteAuxFile("knowledge/opnet.pt", knowledge_->opnet().SerializeToBytes());
    }
  }
  if (after_object_) after_object_(scenario, result, episode.steps(), evaluation, truth);
  result.timings.total_ms = Ms(t_start, Clock::now());
  results_.push_back(result);
  if (settings_.evaluate && settings_.keep_evaluations) {
    if (evaluation.views.size() > 1) evaluation.views.resize(1);  // t1 is enough for forgetting
    evaluations_.push_back(std::move(evaluation));
  }
  if (session_) {
    nlohmann::json objects = nlohmann::json::array();
    for (const auto& r : results_) objects.push_back(ToJson(r));
    session_->SetObjects(objects);
  }
  return result;
}

}  // namespace eta::sim
