// One libFuzzer executable per target: ETA_FUZZ_TARGET names the entry point.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "tests/fuzz/entry_points.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  eta::fuzz::Run(ETA_FUZZ_TARGET, std::string_view(reinterpret_cast<const char*>(data), size));
  return 0;
}
