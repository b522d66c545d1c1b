#pragma once
// One loop step as a session step (engine/session): the images, the step's JSON without its
// candidate list (which goes to candidates.json), the object's name, and a small summary
// {kind, viewpoint, message}. Callers add their own keys (episode, object index ...).
#include <string>

#include "engine/loop/exploration_loop.hpp"
#include "engine/session/session.hpp"

namespace eta {

StepData SessionStepData(const StepRecord& step, const std::string& object);

}  // namespace eta
