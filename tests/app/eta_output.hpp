#pragma once
// Running `eta` with stdout and stderr kept apart (warnings belong on stderr, results on stdout),
// and counting the lines of either that say something.
#include <sys/wait.h>

#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "engine/core/files.hpp"
#include "tests/app/eta_command.hpp"

namespace eta::app_test {

struct EtaOutput {
  int exit_code = -1;  // -1: killed by a signal
  std::string out, err;
};

// `eta <arguments>`; the two streams go through files under `scratch`.
inline EtaOutput RunEtaCapturing(const std::string& arguments,
                                 const std::filesystem::path& scratch) {
  static int counter = 0;
  const std::string stem = "eta_run_" + std::to_string(counter++);
  const auto out = scratch / (stem + ".out"), err = scratch / (stem + ".err");
  const int status = Shell(std::string(ETA_BINARY) + " " + arguments + " > '" + out.string() +
                           "' 2> '" + err.string() + "'");
  EtaOutput result;
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  result.out = ReadFile(out);
  result.err = ReadFile(err);
  return result;
}

inline std::vector<std::string> SplitLines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// How many lines of `text` contain every one of `needles`.
inline size_t CountLines(const std::string& text, const std::vector<std::string>& needles) {
  size_t count = 0;
  for (const auto& line : SplitLines(text)) {
    bool all = true;
    for (const auto& needle : needles) all = all && line.find(needle) != std::string::npos;
    count += all ? 1 : 0;
  }
  return count;
}

}  // namespace eta::app_test
