#include "engine/core/paths.hpp"

#include <cstdlib>
#include <string>
#include <system_error>

#ifndef ETA_SOURCE_DIR
#error "ETA_SOURCE_DIR must be defined for engine/core/paths.cpp (engine/core/CMakeLists.txt)"
#endif

namespace eta {
namespace fs = std::filesystem;

fs::path SourceDir() { return fs::path(ETA_SOURCE_DIR); }

fs::path AssetsDir() {
  if (const char* env = std::getenv("ETA_ASSETS_DIR"); env != nullptr && *env != '\0') return env;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    for (const fs::path& candidate :
         {exe.parent_path() / ".." / "assets", exe.parent_path() / ".." / ".." / "assets"}) {
      if (fs::is_regular_file(candidate / "objects" / "catalogue.json", ec)) {
        return fs::weakly_canonical(candidate, ec);
      }
    }
  }
  return SourceDir() / "assets";
}

fs::path DefaultModelPath(const std::string& name) { return AssetsDir() / "models" / name; }

}  // namespace eta
