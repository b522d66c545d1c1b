// `eta`: the workbench GUI by default, subcommands for headless work.
#include <malloc.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <vector>

#include "app/commands.hpp"
#include "engine/core/error.hpp"

namespace {

void PrintHelp() {
  std::printf(
      "eta — embodied test-time adaptation workbench for robotic grasp detection\n\n"
      "usage: eta [COMMAND] [OPTIONS]   (no command: the GUI)\n\ncommands:\n");
  for (const auto& command : eta::app::AllCommands()) {
    std::printf("  %-18s %s\n      %s %s\n", command.name.c_str(), command.summary.c_str(),
                ("eta " + command.name).c_str(), command.usage.c_str());
  }
  std::printf("\n`eta COMMAND --help` shows one command.\n");
}

// libtorch's OpenMP threads (libgomp) spin ~300 000 rounds after every parallel region before
// they sleep, so between two GG-CNN passes they steal the cores llvmpipe renders on. 100 000
// rounds keep them warm within a pass but idle between stages: `eta bench explore`, 10 episodes,
// quiet machine: step 17.2 ms (render 6.2, detect 10.4) against 19.2-20.1 ms (6.7, 12.0-12.4)
// with the default, with GG-CNN's forward unchanged. libgomp reads the setting when it is loaded,
// before main, so the process re-executes itself once with it set (same pid, same arguments);
// a user's own OMP_WAIT_POLICY or GOMP_SPINCOUNT is left alone.
void ReexecWithShortOpenMpSpin(char** argv) {
  if (std::getenv("OMP_WAIT_POLICY") != nullptr || std::getenv("GOMP_SPINCOUNT") != nullptr)
    return;
  if (setenv("GOMP_SPINCOUNT", "100000", 0) != 0) return;
  execv("/proc/self/exe", argv);  // returns only on failure: carry on with the default spin
}

}  // namespace

int main(int argc, char** argv) {
  ReexecWithShortOpenMpSpin(argv);
  // Keep freed image buffers in the heap instead of returning them to the kernel: re-faulting
  // fresh pages for every 640x480 frame cost ~7 ms of a 13 ms render pass here (measured), and
  // libtorch's per-call tensors behave the same way.
  mallopt(M_MMAP_THRESHOLD, 256 << 20);
  mallopt(M_TRIM_THRESHOLD, 512 << 20);
  std::vector<std::string> words(argv + 1, argv + argc);
  if (!words.empty() && (words[0] == "--help" || words[0] == "-h" || words[0] == "help")) {
    PrintHelp();
    return 0;
  }
  // Longest match first: "bench render" before "bench".
  const eta::app::Command* chosen = nullptr;
  size_t consumed = 0;
  for (const auto& command : eta::app::AllCommands()) {
    const size_t space = command.name.find(' ');
    const size_t n = space == std::string::npos ? 1 : 2;
    if (words.size() < n) continue;
    const std::string joined = n == 1 ? words[0] : words[0] + " " + words[1];
    if (joined == command.name && n > consumed) {
      chosen = &command;
      consumed = n;
    }
  }
  if (chosen == nullptr) {
    if (!words.empty() && words[0].rfind("--", 0) != 0) {
      std::fprintf(stderr, "eta: unknown command '%s' (see eta --help)\n", words[0].c_str());
      return 2;
    }
    static const eta::app::Command gui{"gui", "", "", eta::app::RunGui};
    chosen = &gui;
  }
  std::vector<std::string> rest(words.begin() + consumed, words.end());
  for (const auto& word : rest) {
    if (word == "--help" || word == "-h") {
      std::printf("eta %s %s\n  %s\n", chosen->name.c_str(), chosen->usage.c_str(),
                  chosen->summary.c_str());
      return 0;
    }
  }
  eta::app::Args args(chosen->name, rest);
  try {
    return chosen->run(args);
  } catch (const eta::Error& error) {
    std::fprintf(stderr, "eta %s: %s [%s]\n", chosen->name.c_str(), error.what(),
                 std::string(eta::ToString(error.kind())).c_str());
    return 1;
  } catch (const std::exception& error) {
    std::fprintf(stderr, "eta %s: %s\n", chosen->name.c_str(), error.what());
    return 1;
  }
}
