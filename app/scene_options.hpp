#pragma once
// Flags shared by the commands that build a simulated tabletop: --catalogue, --mesh-folder,
// --object, --domain, --seed.
#include <memory>

#include "app/args.hpp"
#include "sim/assets/catalogue.hpp"
#include "sim/scenario/scenario.hpp"

namespace eta::app {

inline constexpr const char* kSceneFlagsUsage =
    "[--object NAME] [--domain source|target] [--seed S] [--catalogue FILE | --mesh-folder DIR]";

// The built-in catalogue, another catalogue file, or a folder of the user's own meshes.
sim::ObjectCatalogue LoadCatalogue(Args& args);
// Object (default: the catalogue's first target object), domain (default target), seed (0).
// --domain, --object, --seed and --gripper.
sim::ScenarioSettings ReadScenarioSettings(Args& args, const sim::ObjectCatalogue& catalogue);
// --gripper 2f85|2f140: W_max of a Robotiq 2F-85 (0.085 m, the default) or 2F-140 (0.140 m).
double ReadGripperOpening(Args& args);

}  // namespace eta::app
