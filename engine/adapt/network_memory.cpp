#include "engine/adapt/network_memory.hpp"

#include <chrono>
#include <nlohmann/json.hpp>
#include <random>

#include "engine/core/error.hpp"

namespace eta {

std::string NetworkStart::Describe() const {
  switch (kind) {
    case Kind::kSource:
      return "source";
    case Kind::kBase:
      return "base (" + std::to_string(base_objects) + " objects)";
    case Kind::kPoolEntry:
      return "pool entry " + std::to_string(entry) + " (" + entry_object + ")";
    case Kind::kLast:
      return "last adapted";
  }
  return "?";
}

nlohmann::json ToJson(const NetworkStart& s) {
  static const char* kinds[] = {"source", "base", "pool-entry", "last"};
  return {{"kind", kinds[static_cast<int>(s.kind)]},
          {"entry", s.entry},
          {"entry_object", s.entry_object},
          {"base_objects", s.base_objects},
          {"description", s.Describe()}};
}

nlohmann::json ToJson(const ConsolidationReport& r) {
  return {{"ran", r.ran},       {"buffer_views", r.buffer_views}, {"steps", r.steps},
          {"replay", r.replay}, {"loss_before", r.loss_before},   {"loss_after", r.loss_after},
          {"ms", r.ms}};
}

AdaptationMemory::AdaptationMemory(const GraspNetwork& source, AdaptSettings settings)
    : source_(source.Clone()), base_(source.Clone()), settings_(std::move(settings)) {}

NetworkStart AdaptationMemory::Start(GraspNetwork& network, const StateDict* matched_gnet,
                                     int entry, const std::string& entry_object) {
  NetworkStart start;
  const bool first = !started_;
  started_ = true;
  switch (settings_.mode) {
    case AdaptMode::kContinual:
      // The network as the previous object left it (the source for the first object).
      start.kind = first ? NetworkStart::Kind::kSource : NetworkStart::Kind::kLast;
      return start;
    case AdaptMode::kEpisodic:
      network.ImportStateDict(source_.ExportStateDict(), "the source GNet");
      return start;
    case AdaptMode::kPool:
      if (matched_gnet) {
        const std::string where =
            "knowledge pool entry " + std::to_string(entry) + " ('" + entry_object + "')";
        try {
          network.ImportStateDict(*matched_gnet, where);
        } catch (const Error& error) {
          Fail(ErrorKind::kInvalid, where,
               std::string("its stored GNet does not fit the network: ") + error.what());
        }
        start.kind = NetworkStart::Kind::kPoolEntry;
        start.entry = entry;
        start.entry_object = entry_object;
        return start;
      }
      [[fallthrough]];
    case AdaptMode::kConsolidate:
      network.ImportStateDict(base_.ExportStateDict(), "the consolidated base GNet");
      start.kind = base_objects_ > 0 ? NetworkStart::Kind::kBase : NetworkStart::Kind::kSource;
      start.base_objects = base_objects_;
      return start;
  }
  return start;
}

ConsolidationReport AdaptationMemory::Remember(const std::vector<TrainingSample>& samples,
                                               const std::vector<TrainingSample>& replay,
                                               uint64_t seed) {
  ConsolidationReport report;
  const bool consolidates =
      settings_.mode == AdaptMode::kPool || settings_.mode == AdaptMode::kConsolidate;
  if (!consolidates || samples.empty() || settings_.consolidate_steps < 1) return report;
  const auto t0 = std::chrono::steady_clock::now();
  for (const auto& s : samples) buffer_.push_back(s);
  while (static_cast<int>(buffer_.size()) > std::max(1, settings_.buffer_views))
    buffer_.pop_front();
  ++base_objects_;
  report.ran = true;
  report.buffer_views = static_cast<int>(buffer_.size());
  std::vector<const TrainingSample*> all;
  for (const auto& s : buffer_) all.push_back(&s);
  TrainerSettings ts;
  ts.learning_rate = settings_.consolidate_learning_rate > 0 ? settings_.consolidate_learning_rate
                                                             : settings_.learning_rate;
  ts.trainable = settings_.trainable;
  ts.seed = seed;
  GnetTrainer trainer(base_, ts);
  std::mt19937_64 rng(seed * 0x9E3779B97F4A7C15ull + 23);
  const int batch = std::min<int>(std::max(1, settings_.consolidate_batch), all.size());
  const int replay_count = replay.empty() ? 0 : std::max(0, settings_.replay_samples);
  for (int step = 0; step < settings_.consolidate_steps; ++step) {
    std::vector<const TrainingSample*> pick = all;
    std::shuffle(pick.begin(), pick.end(), rng);
    pick.resize(static_cast<size_t>(batch));
    for (int r = 0; r < replay_count; ++r)
      pick.push_back(&replay[std::uniform_int_distribution<size_t>(0, replay.size() - 1)(rng)]);
    const double loss = trainer.Step(pick).total;
    if (step == 0) report.loss_before = loss;
    report.loss_after = loss;
    ++report.steps;
  }
  report.replay = replay_count;
  report.ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return report;
}

void AdaptationMemory::ResetToSource(GraspNetwork& network) {
  network.ImportStateDict(source_.ExportStateDict(), "the source GNet");
  base_ = source_.Clone();
  buffer_.clear();
  base_objects_ = 0;
  started_ = false;
}

}  // namespace eta
