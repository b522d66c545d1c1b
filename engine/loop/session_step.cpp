#include "engine/loop/session_step.hpp"

#include <nlohmann/json.hpp>

namespace eta {

StepData SessionStepData(const StepRecord& step, const std::string& object) {
  StepData data;
  data.rgb = step.frame.rgb;
  data.depth = step.frame.depth;
  data.mask = step.mask;
  nlohmann::json meta = ToJson(step);
  if (meta.contains("decision")) {
    data.candidates = meta["decision"]["candidates"];
    meta["decision"].erase("candidates");
  }
  meta["object"] = object;
  data.summary = {{"kind", meta["kind"]}, {"viewpoint", step.viewpoint}, {"message", step.message}};
  data.meta = std::move(meta);
  return data;
}

}  // namespace eta
