#pragma once
// Flags shared by the commands that build a simulated tabletop: --catalogue, --mesh-folder,
// --mesh-scale, --object, --domain, --seed.
#include <cstdio>
#include <memory>
#include <optional>

#include "app/args.hpp"
#include "sim/assets/catalogue.hpp"
#include "sim/scenario/scenario.hpp"

namespace eta::app {

inline constexpr const char* kSceneFlagsUsage =
    "[--object NAME] [--domain source|target] [--seed S] [--catalogue FILE | --mesh-folder DIR "
    "[--mesh-scale M]]";

// The built-in catalogue, another catalogue file, or a folder of the user's own meshes. For a
// folder, files that cannot be loaded are skipped and every warning is printed to stderr, one
// line each (an object that was skipped fails later, with its own error, when it is asked for).
sim::ObjectCatalogue LoadCatalogue(Args& args);
// --mesh-scale M: metres per mesh unit for --mesh-folder meshes (default 1; 0.001 for files in
// millimetres); empty when not given. Must be positive and finite (kInvalid otherwise).
std::optional<double> ReadMeshScale(Args& args);
// Prints the scan's warnings and skipped files to `out`, one line each, prefixed "warning: ".
void PrintMeshFolderWarnings(const sim::MeshFolderScan& scan, std::FILE* out);
// Object (default: the catalogue's first target object), domain (default target), seed (0).
// --domain, --object, --seed and --gripper.
sim::ScenarioSettings ReadScenarioSettings(Args& args, const sim::ObjectCatalogue& catalogue);
// --gripper 2f85|2f140: W_max of a Robotiq 2F-85 (0.085 m, the default) or 2F-140 (0.140 m).
double ReadGripperOpening(Args& args);

}  // namespace eta::app
