#pragma once
// Running the `eta` executable from a test, as a user would (ETA_BINARY is set by CMake).
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "engine/core/files.hpp"

namespace eta::app_test {

inline int Shell(const std::string& command) { return std::system(command.c_str()); }

// `eta <arguments>` with stdout and stderr into `log`; returns the shell's exit status.
inline int RunEta(const std::string& arguments, const std::filesystem::path& log) {
  return Shell(std::string(ETA_BINARY) + " " + arguments + " > '" + log.string() + "' 2>&1");
}

// `eta dataset generate <arguments> --out <folder>`; false with the command's output in `log`.
inline bool GenerateDataset(const std::string& arguments, const std::filesystem::path& folder,
                            std::string* log) {
  const auto log_path = folder.parent_path() / (folder.filename().string() + ".log");
  const bool ok =
      RunEta("dataset generate " + arguments + " --out '" + folder.string() + "'", log_path) == 0;
  if (!ok && log) *log = ReadFile(log_path);
  return ok;
}

// An empty folder under the system's temporary folder, unique to this process.
inline std::filesystem::path FreshTempFolder(const std::string& prefix) {
  const auto root =
      std::filesystem::temp_directory_path() / (prefix + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(root);
  std::filesystem::create_directories(root);
  return root;
}

}  // namespace eta::app_test
