#pragma once
// The view profile of revisit sequences (docs/method.md §4, "Which view decides"): for every
// placement, which of the V viewpoints decide a grasp and their best score S, explored with GNet
// frozen. Since a view's decision does not depend on the order the views are visited in (GNet
// adapts only after the episode), the profile gives every start strategy's EE exactly, the random
// ones as the expectation over their draws, and it shows where a revisit's deciding views sit
// against its first visit's. Written by `eta bench views`; torch-free, GL-free.
#include <cstdint>
#include <filesystem>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "engine/explore/viewpoints.hpp"

namespace eta {

struct PlacementProfile {
  std::string object, category;
  uint64_t seed = 0;             // scenario seed
  double yaw_degrees = 0.0;      // the object's true yaw (diagnostic only; no method reads it)
  double t1_axis_degrees = 0.0;  // the t1 mask's principal axis (what the knowledge module sees)
  std::vector<bool> decided;     // per viewpoint t_1..t_V: S >= epsilon
  std::vector<double> score;     // per viewpoint: the best candidate's S (0: none kept)
};

// One revisit sequence: 2n placements, the objects once over and then again in the same order.
struct RevisitProfile {
  uint64_t run_seed = 0;
  std::vector<PlacementProfile> placements;
};

void SaveViewProfiles(const std::vector<RevisitProfile>& runs, const std::filesystem::path& file);
// Error(kParse) naming the file and the field for a malformed or inconsistent profile.
std::vector<RevisitProfile> LoadViewProfiles(const std::filesystem::path& file);

// EE of visiting `order` (0-based viewpoints) on a placement: 1 / (position of the first deciding
// view + 1), 0 when none decides.
double OrderEe(const std::vector<int>& order, const std::vector<bool>& decided);

// The observation group the loop reports as the best of an SE exploration (EpisodeSummary's
// best_group): the group whose best S is highest over the views visited up to the decision.
int SequentialBestGroup(const PlacementProfile& placement, int groups, int per_group);

struct StrategyEe {
  std::string name;
  double first_ee = 0.0, second_ee = 0.0;  // mean over the visits
};

struct ViewProfileReport {
  int runs = 0, objects = 0, groups = 0, per_group = 0;
  std::vector<double> decided_share;  // per viewpoint: share of all placements it decides
  double first_decided = 0.0, second_decided = 0.0;  // share of visits some view decides
  // SE, RV, RO, SO, KR world (the stored group as it is), KR turned (in the object's frame), oracle
  std::vector<StrategyEe> strategies;
  // Second visits whose first visit decided: the share in which the first visit's best group
  // holds a deciding view, taken as stored (world) and turned with the object; o1 for reference.
  int paired = 0;
  double world_group_hit = 0.0, turned_group_hit = 0.0, first_group_hit = 0.0;
};

// KR on a second visit starts where OPNet, trained on its first visit's entry, would: the first
// visit's best group in the object's frame, turned back to the world by the second visit's axis
// (ToObjectFrameGroup, ToWorldGroup); "world groups" starts at the stored group as it is.
ViewProfileReport AnalyseViewProfiles(const std::vector<RevisitProfile>& runs,
                                      const ViewpointSettings& viewpoints);
nlohmann::json ToJson(const ViewProfileReport& report);
std::string FormatViewProfileReport(const ViewProfileReport& report);  // markdown tables

}  // namespace eta
