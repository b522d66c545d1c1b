#include "engine/core/limits.hpp"

#include <charconv>
#include <cstdlib>
#include <string>

#include "engine/core/error.hpp"

namespace eta {
namespace {

void Override(const char* variable, std::uint64_t& value) {
  const char* text = std::getenv(variable);
  if (text == nullptr || *text == '\0') return;
  const std::string_view view(text);
  std::uint64_t parsed = 0;
  const auto [end, ec] = std::from_chars(view.data(), view.data() + view.size(), parsed);
  if (ec != std::errc() || end != view.data() + view.size() || parsed == 0) {
    Fail(ErrorKind::kInvalid, variable,
         "expected a positive integer, got \"" + std::string(view) + "\"");
  }
  value = parsed;
}

std::uint64_t Read(std::string_view bytes, size_t offset, size_t size, bool little_endian) {
  std::uint64_t value = 0;
  for (size_t i = 0; i < size; ++i) {
    const auto byte = static_cast<std::uint8_t>(bytes[offset + (little_endian ? size - 1 - i : i)]);
    value = (value << 8) | byte;
  }
  return value;
}

std::optional<ImageDimensions> PeekPng(std::string_view bytes) {
  // Signature, then the IHDR chunk: length (4), "IHDR", width (4, big-endian), height (4).
  if (bytes.size() < 24 || bytes.compare(0, 8, "\x89PNG\r\n\x1a\n") != 0 ||
      bytes.compare(12, 4, "IHDR") != 0) {
    return std::nullopt;
  }
  return ImageDimensions{Read(bytes, 16, 4, false), Read(bytes, 20, 4, false)};
}

std::optional<ImageDimensions> PeekTiff(std::string_view bytes) {
  // Classic TIFF: "II*\0" or "MM\0*", offset of the first IFD; the IFD is a 2-byte count of
  // 12-byte entries (tag, type, count, value). ImageWidth = 256, ImageLength = 257.
  if (bytes.size() < 8) return std::nullopt;
  bool little = false;
  if (bytes.compare(0, 4, std::string_view("II*\0", 4)) == 0) {
    little = true;
  } else if (bytes.compare(0, 4, std::string_view("MM\0*", 4)) != 0) {
    return std::nullopt;
  }
  const std::uint64_t ifd = Read(bytes, 4, 4, little);
  if (ifd > bytes.size() || bytes.size() - ifd < 2) return std::nullopt;
  const std::uint64_t count = Read(bytes, ifd, 2, little);
  std::optional<std::uint64_t> width, height;
  for (std::uint64_t i = 0; i < count; ++i) {
    const std::uint64_t entry = ifd + 2 + 12 * i;
    if (entry + 12 > bytes.size()) break;
    const std::uint64_t tag = Read(bytes, entry, 2, little);
    const std::uint64_t type = Read(bytes, entry + 2, 2, little);
    if (tag != 256 && tag != 257) continue;
    std::uint64_t value = 0;
    if (type == 3) {
      value = Read(bytes, entry + 8, 2, little);  // SHORT, left-justified in the value field
    } else if (type == 4) {
      value = Read(bytes, entry + 8, 4, little);  // LONG
    } else {
      continue;
    }
    (tag == 256 ? width : height) = value;
  }
  if (!width || !height) return std::nullopt;
  return ImageDimensions{*width, *height};
}

}  // namespace

InputLimits CurrentInputLimits() {
  InputLimits limits;
  Override("ETA_MAX_FILE_BYTES", limits.max_file_bytes);
  Override("ETA_MAX_IMAGE_PIXELS", limits.max_image_pixels);
  Override("ETA_MAX_POOL_ENTRIES", limits.max_pool_entries);
  return limits;
}

void CheckFileBytes(std::uint64_t bytes, std::string_view where, const InputLimits& limits) {
  if (bytes > limits.max_file_bytes) {
    Fail(ErrorKind::kResource, where,
         "file is " + std::to_string(bytes) + " bytes, more than the limit of " +
             std::to_string(limits.max_file_bytes) + " (ETA_MAX_FILE_BYTES)");
  }
}

void CheckImagePixels(std::uint64_t width, std::uint64_t height, std::string_view where,
                      const InputLimits& limits) {
  // Compared without the product overflowing: width * height > max <=> width > max / height.
  if (height != 0 && width > limits.max_image_pixels / height) {
    Fail(ErrorKind::kResource, where,
         "image is " + std::to_string(width) + "x" + std::to_string(height) +
             " pixels, more than the limit of " + std::to_string(limits.max_image_pixels) +
             " (ETA_MAX_IMAGE_PIXELS)");
  }
}

void CheckPoolEntries(std::uint64_t entries, std::string_view where, const InputLimits& limits) {
  if (entries > limits.max_pool_entries) {
    Fail(ErrorKind::kResource, where,
         std::to_string(entries) + " entries, more than the limit of " +
             std::to_string(limits.max_pool_entries) + " (ETA_MAX_POOL_ENTRIES)");
  }
}

std::optional<ImageDimensions> PeekImageDimensions(std::string_view bytes) {
  if (auto png = PeekPng(bytes)) return png;
  return PeekTiff(bytes);
}

void CheckImageHeader(std::string_view bytes, std::string_view where, const InputLimits& limits) {
  if (const auto size = PeekImageDimensions(bytes)) {
    CheckImagePixels(size->width, size->height, where, limits);
  }
}

}  // namespace eta
