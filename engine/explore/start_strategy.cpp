#include "engine/explore/start_strategy.hpp"

#include <cctype>
#include <random>
#include <string>

#include "engine/core/error.hpp"

namespace eta {
namespace {

// Uniform index in [0, n) from one 64-bit draw (Lemire's multiply-shift; bias < n / 2^64).
int DrawIndex(std::mt19937_64& rng, int n) {
  const unsigned __int128 product =
      static_cast<unsigned __int128>(rng()) * static_cast<uint64_t>(n);
  return static_cast<int>(product >> 64);
}

void CheckShape(int groups, int per_group) {
  if (groups < 1 || per_group < 1) {
    Fail(ErrorKind::kInvalid, "VisitOrder",
         "need at least one group and one viewpoint per group, got " + std::to_string(groups) +
             " x " + std::to_string(per_group));
  }
}

std::vector<int> CyclicFrom(int start, int count) {
  std::vector<int> order(count);
  for (int i = 0; i < count; ++i) order[i] = (start + i) % count;
  return order;
}

}  // namespace

std::string_view ToString(StartStrategy strategy) {
  switch (strategy) {
    case StartStrategy::kSequential:
      return "SE";
    case StartStrategy::kRandomViewpoint:
      return "RV";
    case StartStrategy::kRandomObservation:
      return "RO";
    case StartStrategy::kSequentialObservation:
      return "SO";
    case StartStrategy::kKnowledge:
      return "KR";
  }
  return "?";
}

StartStrategy ParseStartStrategy(std::string_view name) {
  std::string lower;
  for (char c : name)
    lower.push_back(static_cast<char>(std::tolower(static_cast<unsigned char>(c))));
  if (lower == "se") return StartStrategy::kSequential;
  if (lower == "rv") return StartStrategy::kRandomViewpoint;
  if (lower == "ro") return StartStrategy::kRandomObservation;
  if (lower == "so") return StartStrategy::kSequentialObservation;
  if (lower == "kr" || lower == "knowledge") return StartStrategy::kKnowledge;
  Fail(ErrorKind::kInvalid, "start strategy",
       "expected SE, RV, RO, SO or KR (knowledge), got '" + std::string(name) + "'");
}

std::vector<int> KnowledgeOrder(int groups, int per_group, int knowledge_group, bool wrap) {
  CheckShape(groups, per_group);
  if (knowledge_group < 0 || knowledge_group >= groups) {
    Fail(ErrorKind::kInvalid, "VisitOrder(KR)",
         "knowledge group " + std::to_string(knowledge_group) + " outside [0, " +
             std::to_string(groups) + ")");
  }
  const int count = groups * per_group;
  const int start = knowledge_group * per_group;
  std::vector<int> order = CyclicFrom(start, count);
  if (!wrap) order.resize(count - start);
  return order;
}

std::vector<int> VisitOrder(StartStrategy strategy, int groups, int per_group, uint64_t seed,
                            int knowledge_group) {
  CheckShape(groups, per_group);
  const int count = groups * per_group;
  std::mt19937_64 rng(seed);
  switch (strategy) {
    case StartStrategy::kSequential:
      return CyclicFrom(0, count);
    case StartStrategy::kRandomViewpoint:
      return CyclicFrom(DrawIndex(rng, count), count);
    case StartStrategy::kRandomObservation:
      return CyclicFrom(DrawIndex(rng, groups) * per_group, count);
    case StartStrategy::kSequentialObservation: {
      std::vector<int> order;
      order.reserve(count);
      for (int g = 0; g < groups; ++g) {
        const int start = DrawIndex(rng, per_group);
        for (int i = 0; i < per_group; ++i)
          order.push_back(g * per_group + (start + i) % per_group);
      }
      return order;
    }
    case StartStrategy::kKnowledge:
      return KnowledgeOrder(groups, per_group, knowledge_group, true);
  }
  Fail(ErrorKind::kInvalid, "VisitOrder", "unknown strategy");
}

}  // namespace eta
