#pragma once
// Command-line options of the workbench shared by `eta gui` and `eta screenshot --ui`:
// --size WxH --weights FILE --steps N --help-overlay --truth --session DIR --step N --compare DIR
// --record DIR --source-cache DIR|none
// --camera-tab views|annotate --annotator NAME --tab plots|log|sessions, plus the scenario options
// and the method's loop and adaptation flags (app/method_options.hpp), so the worker starts with
// them.
#include "app/args.hpp"
#include "sim/assets/catalogue.hpp"
#include "ui/workbench.hpp"

namespace eta::app {

ui::WorkbenchOptions ReadWorkbenchOptions(Args& args, const sim::ObjectCatalogue& catalogue);

}  // namespace eta::app
