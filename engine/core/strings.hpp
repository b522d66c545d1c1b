#pragma once
// Small text helpers shared by the command line and the experiment definitions.
#include <string>
#include <vector>

namespace eta {

// "a,b,,c" -> {"a", "b", "c"} (empty items dropped).
std::vector<std::string> SplitList(const std::string& text);

}  // namespace eta
