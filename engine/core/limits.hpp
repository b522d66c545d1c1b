#pragma once
// Size limits on outside input, checked before anything is allocated for it, so an oversized or
// crafted file is refused with Error(kResource) naming the file and the limit instead of
// exhausting memory. Defaults fit every dataset and session the workbench knows with a wide
// margin; each can be changed per process through the environment (a positive integer):
//   ETA_MAX_FILE_BYTES    any file read whole (default 1 GiB)
//   ETA_MAX_IMAGE_PIXELS  width x height of a decoded depth/colour image (default 64 Mpx)
//   ETA_MAX_POOL_ENTRIES  entries of a knowledge/candidate pool (default 1,000,000)
// Mesh limits (file bytes, vertices, triangles) are sim::MeshLimits, passed to LoadMesh.
#include <cstdint>
#include <optional>
#include <string_view>

namespace eta {

struct InputLimits {
  std::uint64_t max_file_bytes = 1ull << 30;
  std::uint64_t max_image_pixels = 1ull << 26;
  std::uint64_t max_pool_entries = 1'000'000;
};

// The defaults with the environment's overrides applied; a malformed override -> Error(kInvalid)
// naming the variable.
InputLimits CurrentInputLimits();

// Error(kResource) naming `where` when `bytes` exceeds limits.max_file_bytes.
void CheckFileBytes(std::uint64_t bytes, std::string_view where, const InputLimits& limits);
// Error(kResource) naming `where` when width x height exceeds limits.max_image_pixels.
void CheckImagePixels(std::uint64_t width, std::uint64_t height, std::string_view where,
                      const InputLimits& limits);
// Error(kResource) naming `where` when `entries` exceeds limits.max_pool_entries.
void CheckPoolEntries(std::uint64_t entries, std::string_view where, const InputLimits& limits);

struct ImageDimensions {
  std::uint64_t width = 0;
  std::uint64_t height = 0;
};
// Width and height from a PNG or TIFF header (first image), without decoding; empty for other
// formats or a header too short to tell (the decoder then reports it).
std::optional<ImageDimensions> PeekImageDimensions(std::string_view bytes);
// PeekImageDimensions + CheckImagePixels: call before handing `bytes` to a decoder.
void CheckImageHeader(std::string_view bytes, std::string_view where, const InputLimits& limits);

}  // namespace eta
