#pragma once
// Crash-safe file output: everything the workbench records is written to a temporary file in the
// same directory, flushed, and renamed over the target, so a reader never sees half a file.
#include <filesystem>
#include <string>
#include <string_view>

namespace eta {

// Writes `bytes` to `path` atomically (temp file + fsync + rename). Creates parent directories.
void WriteFileAtomic(const std::filesystem::path& path, std::string_view bytes);

// Reads a whole file; throws Error(kNotFound) / Error(kIo) naming the path.
std::string ReadFile(const std::filesystem::path& path);

}  // namespace eta
