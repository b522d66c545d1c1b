#pragma once
// Where adaptation keeps what it learnt (docs/method.md §7, "Where knowledge lives"): the source
// weights, the consolidated base and a bounded buffer of every pseudo-labelled view so far. Per
// object, Start() loads the network the object's adaptation starts from (AdaptMode) and Remember()
// takes the object's samples in afterwards, consolidating the base. The pool entries' own GNets
// are kept by the knowledge pool (KnowledgeEntry::gnet); Start() is handed the matched one.
// Torch-free.
#include <cstdint>
#include <deque>
#include <string>
#include <vector>

#include "engine/adapt/adaptation.hpp"
#include "engine/gnet/network.hpp"
#include "engine/gnet/state_dict.hpp"
#include "engine/gnet/trainer.hpp"

namespace eta {

// The network an object started from.
struct NetworkStart {
  enum class Kind { kSource, kBase, kPoolEntry, kLast };
  Kind kind = Kind::kSource;
  int entry = -1;                // kPoolEntry: the pool entry
  std::string entry_object;      // ... and its object
  int base_objects = 0;          // kBase: objects consolidated into it so far
  std::string Describe() const;  // "source", "base (3 objects)", "pool entry 4 (comb)", "last"
};

nlohmann::json ToJson(const NetworkStart& start);

struct ConsolidationReport {
  bool ran = false;
  int buffer_views = 0, steps = 0, replay = 0;
  double loss_before = 0.0, loss_after = 0.0;  // the first and the last step's batch loss
  double ms = 0.0;
};

nlohmann::json ToJson(const ConsolidationReport& report);

class AdaptationMemory {
 public:
  // `source` is copied: the weights every mode can go back to.
  AdaptationMemory(const GraspNetwork& source, AdaptSettings settings);

  void set_settings(const AdaptSettings& settings) { settings_ = settings; }
  const AdaptSettings& settings() const { return settings_; }

  // Loads into `network` the weights the next object starts from. `matched_gnet` is the GNet
  // stored with the pool entry retrieval matched (null: no match or none stored); it is used in
  // the pool mode only. A stored GNet that does not fit `network` is an Error naming the entry.
  NetworkStart Start(GraspNetwork& network, const StateDict* matched_gnet = nullptr, int entry = -1,
                     const std::string& entry_object = {});
  // After the object's adaptation: its samples join the buffer and, in the pool and consolidate
  // modes, the base is trained on the buffer (+ replay source samples).
  ConsolidationReport Remember(const std::vector<TrainingSample>& samples,
                               const std::vector<TrainingSample>& replay, uint64_t seed);
  // Back to the source weights: `network`, the base and the buffer (the GUI's reset).
  void ResetToSource(GraspNetwork& network);

  size_t buffered_views() const { return buffer_.size(); }
  int base_objects() const { return base_objects_; }
  const GraspNetwork& base() const { return base_; }
  const GraspNetwork& source() const { return source_; }

 private:
  GraspNetwork source_;
  GraspNetwork base_;
  AdaptSettings settings_;
  std::deque<TrainingSample> buffer_;
  int base_objects_ = 0;
  bool started_ = false;
};

}  // namespace eta
