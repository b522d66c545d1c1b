#pragma once
// The `eta` subcommands. Each lives in its own app/cmd_*.cpp and is listed once in commands.cpp.
#include <span>
#include <string>
#include <vector>

#include "app/args.hpp"

namespace eta::app {

struct Command {
  std::string name;     // e.g. "screenshot" or "bench render" (two words for grouped commands)
  std::string usage;    // one line of flags
  std::string summary;  // one sentence
  int (*run)(Args& args);
};

const std::vector<Command>& AllCommands();

// Implemented in app/cmd_*.cpp.
int RunGui(Args& args);
int RunDemo(Args& args);
int RunScreenshot(Args& args);
int RunBenchRender(Args& args);
int RunAssetsGenerate(Args& args);
int RunAssetsList(Args& args);
int RunSessionInfo(Args& args);
int RunSessionExportCornell(Args& args);
int RunDatasetGenerate(Args& args);
int RunExplore(Args& args);
int RunBenchExplore(Args& args);
int RunPredict(Args& args);
int RunTrain(Args& args);
int RunEval(Args& args);
int RunBenchGnet(Args& args);
int RunBenchTable(Args& args);
int RunBenchMerge(Args& args);
int RunBenchAblation(Args& args);
int RunSweep(Args& args);
int RunRun(Args& args);
int RunBenchAdapt(Args& args);
int RunBenchRecognition(Args& args);
int RunBenchViews(Args& args);
int RunTrainEncoder(Args& args);

}  // namespace eta::app
