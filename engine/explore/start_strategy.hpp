#pragma once
// Start-view strategies (docs/method.md §8 ablation): the order in which the V = G * m viewpoints
// are visited. Orders are 0-based viewpoint indices; every order visits every viewpoint exactly
// once, so "explore until a grasp" can always run to the end of the trajectory.
//
//   SE  sequential: t_1, t_2, ..., t_V.
//   RV  random viewpoint: a uniformly random start t_s, then t_{s+1}, ... wrapping to t_1.
//   RO  random observation: a uniformly random group o_g, starting at its first viewpoint, then
//       sequential wrapping (same as KR with a random group).
//   SO  sequential observation, random viewpoint: groups in order o_1..o_G; inside each group a
//       uniformly random start viewpoint, then the group's others cyclically.
//   KR  knowledge retrieval: the group o_k predicted by OPNet first. Algorithm 1 writes
//       OV = {o_f, t_{3f-1}, ..., t_V}: o_f stands for its first viewpoint t_{m(f-1)+1} (the
//       observation position), followed by the rest of the trajectory t_{m(f-1)+2}..t_V. The
//       paper's set stops at t_V; we then wrap to t_1..t_{m(f-1)} so that every viewpoint stays
//       reachable by exploration (wrap = false gives the paper's truncated set). For a new
//       object (no knowledge hit) the caller passes k = 0, which is SE.
//
// Randomness: std::mt19937_64 seeded with the explicit seed; indices are drawn with a
// multiply-shift mapping (not std::uniform_int_distribution, whose output differs between
// standard libraries) so that a seed gives the same order everywhere.
#include <cstdint>
#include <string_view>
#include <vector>

namespace eta {

enum class StartStrategy {
  kSequential,             // SE
  kRandomViewpoint,        // RV
  kRandomObservation,      // RO
  kSequentialObservation,  // SO
  kKnowledge,              // KR
};

// Short names "SE", "RV", "RO", "SO", "KR".
std::string_view ToString(StartStrategy strategy);
// Accepts the short names (case-insensitive) and "knowledge"; Error(kInvalid) otherwise.
StartStrategy ParseStartStrategy(std::string_view name);

// Throws Error(kInvalid) for groups < 1, per_group < 1, or (KR) knowledge_group outside
// [0, groups). `knowledge_group` is ignored by the other strategies.
std::vector<int> VisitOrder(StartStrategy strategy, int groups, int per_group, uint64_t seed,
                            int knowledge_group = 0);

// KR order for a predicted group k (0-based). wrap = false: the paper's OV, ending at t_V.
std::vector<int> KnowledgeOrder(int groups, int per_group, int knowledge_group, bool wrap = true);

}  // namespace eta
