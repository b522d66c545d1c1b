#pragma once
// Shared helpers for the GNet tests.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <initializer_list>
#include <optional>
#include <string>

#include "engine/core/error.hpp"

namespace eta::test {

// /work/shared (the reference data) through ETA_SHARED_DIR, as CTest sets it; empty if absent.
inline std::optional<std::filesystem::path> SharedDir() {
  const char* dir = std::getenv("ETA_SHARED_DIR");
  if (dir == nullptr || !std::filesystem::is_directory(dir)) return std::nullopt;
  return std::filesystem::path(dir);
}

inline std::optional<std::filesystem::path> ReferenceWeights() {
  const auto shared = SharedDir();
  if (!shared) return std::nullopt;
  const auto path = *shared / "reference/ggcnn-cornell/ggcnn_epoch_23_cornell_statedict.pt";
  if (!std::filesystem::exists(path)) return std::nullopt;
  return path;
}

class TempDir {
 public:
  explicit TempDir(const std::string& tag) {
    static int counter = 0;
    path_ = std::filesystem::temp_directory_path() /
            ("eta_" + tag + "_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() { std::filesystem::remove_all(path_); }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

// Runs `f`, expects an eta::Error of `kind` whose message contains every one of `parts`.
template <typename F>
void ExpectError(F&& f, ErrorKind kind, std::initializer_list<std::string> parts) {
  try {
    f();
    ADD_FAILURE() << "expected an eta::Error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), kind) << e.what();
    for (const auto& part : parts) {
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos)
          << "'" << part << "' not in: " << e.what();
    }
  }
}

}  // namespace eta::test
