#pragma once
// The parsers of outside input as fuzz entry points. Each feeds arbitrary bytes through the same
// public function the workbench uses (writing them to a scratch file first where the parser takes
// a path) and checks the contract every parser promises: it returns, or it throws eta::Error.
// Any other exception escapes (libFuzzer reports it as a crash; the regression test fails), and a
// broken round-trip invariant aborts.
//
// The same functions run under libFuzzer (fuzz_main.cpp, ETA_FUZZ=ON, scripts/fuzz) and under the
// normal test suite (regression_test.cpp replays tests/fuzz/<target>/{corpus,regressions}/*).
#include <string>
#include <string_view>
#include <vector>

namespace eta::fuzz {

struct Target {
  std::string name;  // also the folder tests/fuzz/<name>/
  void (*run)(std::string_view bytes);
};

const std::vector<Target>& Targets();
// Runs the named target on `bytes`; an unknown name aborts.
void Run(std::string_view target, std::string_view bytes);

}  // namespace eta::fuzz
