#include "engine/loop/step_recorder.hpp"

#include <nlohmann/json.hpp>

#include "engine/core/error.hpp"

namespace eta {

StepData SessionStepData(const StepRecord& step, const std::string& object, int object_index) {
  StepData data;
  data.rgb = step.frame.rgb;
  data.depth = step.frame.depth;
  data.mask = step.mask;
  nlohmann::json meta = ToJson(step);
  const bool has_decision = meta.contains("decision");
  if (has_decision) {
    data.candidates = meta["decision"]["candidates"];
    meta["decision"].erase("candidates");
  }
  meta["object"] = object;
  meta["object_index"] = object_index;
  data.summary = {
      {"kind", meta["kind"]},
      {"viewpoint", step.viewpoint},
      {"message", step.message},
      {"object", object},
      {"object_index", object_index},
      {"decision", has_decision ? meta["decision"]["action"] : nlohmann::json("")},
      {"best_score", has_decision ? meta["decision"]["best_score"] : nlohmann::json(nullptr)}};
  data.meta = std::move(meta);
  return data;
}

StepRecorder::StepRecorder(SessionWriter& writer, bool verify_recorded)
    : writer_(writer), recorded_before_(verify_recorded ? writer.next_step() : 0) {
  if (recorded_before_ > 0) recorded_.emplace(SessionReader::Open(writer_.dir()));
}

int StepRecorder::Record(const StepRecord& step, const std::string& object, int object_index) {
  if (step.frame.rgb.empty()) return -1;
  const StepData data = SessionStepData(step, object, object_index);
  if (replayed_ < recorded_before_) {
    const StepData on_disk = recorded_->LoadStep(replayed_);
    if (on_disk.summary != data.summary || on_disk.candidates != data.candidates) {
      Fail(ErrorKind::kInvalid, writer_.dir().string(),
           "--resume: step " + std::to_string(replayed_) +
               " on disk differs from the same step run again; the session was recorded with "
               "other settings, weights or seed (nothing was written)");
    }
    return replayed_++;
  }
  return writer_.AppendStep(data);
}

}  // namespace eta
