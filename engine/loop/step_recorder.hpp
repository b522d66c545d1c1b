#pragma once
// One way a loop step becomes a session step (engine/session), for every host that records:
// `eta run --session`, `eta explore --session [--resume]` and the workbench. The step's images,
// its JSON without the candidate list (which goes to candidates.json), the object's name and its
// position in the run, and a small summary the session browser lists:
//   {kind, viewpoint, message, object, object_index, decision, best_score}.
#include <optional>
#include <string>

#include "engine/loop/exploration_loop.hpp"
#include "engine/session/session.hpp"

namespace eta {

StepData SessionStepData(const StepRecord& step, const std::string& object, int object_index);

class StepRecorder {
 public:
  // `writer` must outlive the recorder. With `verify_recorded` (a resumed session) the steps the
  // session already holds are not written again: the loop is deterministic for its seed, so each
  // re-run step is compared with the one on disk at its position instead.
  explicit StepRecorder(SessionWriter& writer, bool verify_recorded = false);

  // Writes the step and returns its session index; -1 when the step carries no images (an
  // unreachable viewpoint, the grasp execution). A re-run step that differs from the recorded
  // one -> Error(kInvalid) naming the session: it was recorded with other settings, weights or
  // seed, and nothing is written.
  int Record(const StepRecord& step, const std::string& object, int object_index);

  int recorded_before() const { return recorded_before_; }  // steps found on disk
  int replayed() const { return replayed_; }                // of those, re-run and verified
  SessionWriter& writer() { return writer_; }

 private:
  SessionWriter& writer_;
  std::optional<SessionReader> recorded_;  // the session as it was when the recorder started
  int recorded_before_ = 0;
  int replayed_ = 0;
};

}  // namespace eta
