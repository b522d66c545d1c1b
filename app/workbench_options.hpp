#pragma once
// Command-line options of the workbench shared by `eta gui` and `eta screenshot --ui`:
// --size WxH --weights FILE --steps N --help-overlay --session DIR --step N --compare DIR
// --record DIR
// --camera-tab views|annotate --annotator NAME --tab plots|log|sessions, plus the scenario options.
#include "app/args.hpp"
#include "sim/assets/catalogue.hpp"
#include "ui/workbench.hpp"

namespace eta::app {

ui::WorkbenchOptions ReadWorkbenchOptions(Args& args, const sim::ObjectCatalogue& catalogue);

}  // namespace eta::app
