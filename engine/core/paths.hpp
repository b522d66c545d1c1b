#pragma once
// Where the project's data lives at run time. Only paths.cpp knows the build's source directory,
// so every other object file is identical across checkouts (ccache hits in clean clones).
#include <filesystem>

namespace eta {

// The source tree the binary was built from (compiled in).
std::filesystem::path SourceDir();

// assets/: $ETA_ASSETS_DIR if set, else the first of <exe>/../assets, <exe>/../../assets that
// holds a catalogue, else SourceDir()/assets.
std::filesystem::path AssetsDir();

// assets/models/<name>, e.g. DefaultModelPath("ggcnn_source.pt").
std::filesystem::path DefaultModelPath(const std::string& name);

}  // namespace eta
