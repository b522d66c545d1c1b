#include "engine/explore/view_profile.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <nlohmann/json.hpp>

#include "engine/core/error.hpp"
#include "engine/core/files.hpp"
#include "engine/explore/start_strategy.hpp"

namespace eta {
namespace {

std::vector<int> Cyclic(int start, int count) {
  std::vector<int> order(count);
  for (int i = 0; i < count; ++i) order[i] = (start + i) % count;
  return order;
}

// SO's expectation: every combination of in-group start viewpoints, equally likely.
double SequentialObservationEe(const std::vector<bool>& decided, int groups, int per_group) {
  int combinations = 1;
  for (int g = 0; g < groups; ++g) combinations *= per_group;
  double sum = 0.0;
  for (int c = 0; c < combinations; ++c) {
    std::vector<int> order;
    int code = c;
    for (int g = 0; g < groups; ++g) {
      const int start = code % per_group;
      code /= per_group;
      for (int i = 0; i < per_group; ++i) order.push_back(g * per_group + (start + i) % per_group);
    }
    sum += OrderEe(order, decided);
  }
  return sum / combinations;
}

bool GroupDecides(const std::vector<bool>& decided, int group, int per_group) {
  for (int i = 0; i < per_group; ++i)
    if (decided[static_cast<size_t>(group * per_group + i)]) return true;
  return false;
}

void Check(bool ok, const std::filesystem::path& file, const std::string& what) {
  if (!ok) Fail(ErrorKind::kParse, file.string(), what);
}

}  // namespace

double OrderEe(const std::vector<int>& order, const std::vector<bool>& decided) {
  for (size_t i = 0; i < order.size(); ++i)
    if (decided[static_cast<size_t>(order[i])]) return 1.0 / static_cast<double>(i + 1);
  return 0.0;
}

int SequentialBestGroup(const PlacementProfile& p, int groups, int per_group) {
  std::vector<double> group_best(static_cast<size_t>(groups),
                                 -std::numeric_limits<double>::infinity());
  int best = -1;
  double best_score = 0.0;
  for (int v = 0; v < groups * per_group; ++v) {
    const int g = v / per_group;
    double& gb = group_best[static_cast<size_t>(g)];
    gb = std::max(gb, p.score[static_cast<size_t>(v)]);
    if (best < 0 || gb > best_score) {
      best = g;
      best_score = gb;
    }
    if (p.decided[static_cast<size_t>(v)]) break;
  }
  return best;
}

void SaveViewProfiles(const std::vector<RevisitProfile>& runs, const std::filesystem::path& file) {
  nlohmann::json j = {{"format", "eta-view-profile"}, {"version", 1}};
  nlohmann::json list = nlohmann::json::array();
  for (const RevisitProfile& run : runs) {
    nlohmann::json placements = nlohmann::json::array();
    for (const PlacementProfile& p : run.placements)
      placements.push_back({{"object", p.object},
                            {"category", p.category},
                            {"seed", p.seed},
                            {"yaw_degrees", p.yaw_degrees},
                            {"t1_axis_degrees", p.t1_axis_degrees},
                            {"decided", p.decided},
                            {"score", p.score}});
    list.push_back({{"run_seed", run.run_seed}, {"placements", placements}});
  }
  j["runs"] = list;
  WriteFileAtomic(file, j.dump(1));
}

std::vector<RevisitProfile> LoadViewProfiles(const std::filesystem::path& file) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(ReadFile(file));
  } catch (const nlohmann::json::exception& e) {
    Fail(ErrorKind::kParse, file.string(), std::string("not JSON: ") + e.what());
  }
  Check(j.value("format", "") == "eta-view-profile", file,
        "format: expected \"eta-view-profile\" (a file written by eta bench views --out)");
  std::vector<RevisitProfile> runs;
  try {
    for (const auto& r : j.at("runs")) {
      RevisitProfile run;
      run.run_seed = r.at("run_seed").get<uint64_t>();
      for (const auto& q : r.at("placements")) {
        PlacementProfile p;
        p.object = q.at("object").get<std::string>();
        p.category = q.at("category").get<std::string>();
        p.seed = q.at("seed").get<uint64_t>();
        p.yaw_degrees = q.at("yaw_degrees").get<double>();
        p.t1_axis_degrees = q.at("t1_axis_degrees").get<double>();
        p.decided = q.at("decided").get<std::vector<bool>>();
        p.score = q.at("score").get<std::vector<double>>();
        Check(p.decided.size() == p.score.size() && !p.decided.empty(), file,
              "runs.placements (" + p.object + "): decided and score need one value per view");
        run.placements.push_back(std::move(p));
      }
      Check(run.placements.size() % 2 == 0, file,
            "runs.placements: a revisit sequence holds every object twice (an even count)");
      runs.push_back(std::move(run));
    }
  } catch (const nlohmann::json::exception& e) {
    Fail(ErrorKind::kParse, file.string(), std::string("runs: ") + e.what());
  }
  return runs;
}

ViewProfileReport AnalyseViewProfiles(const std::vector<RevisitProfile>& runs,
                                      const ViewpointSettings& viewpoints) {
  const int groups = viewpoints.observation_groups, per_group = viewpoints.views_per_group;
  ViewProfileReport report;
  report.runs = static_cast<int>(runs.size());
  report.groups = groups;
  report.per_group = per_group;
  const int views = groups * per_group;
  report.decided_share.assign(static_cast<size_t>(views), 0.0);
  const std::vector<std::string> names = {"SE",       "RV",        "RO",    "SO",
                                          "KR world", "KR turned", "oracle"};
  for (const auto& n : names) report.strategies.push_back({n, 0.0, 0.0});
  int placements = 0, visits = 0;
  for (const RevisitProfile& run : runs) {
    const size_t n = run.placements.size() / 2;
    report.objects = static_cast<int>(n);
    for (size_t i = 0; i < 2 * n; ++i) {
      const PlacementProfile& p = run.placements[i];
      if (static_cast<int>(p.decided.size()) != views)
        Fail(ErrorKind::kInvalid, "view profile (" + p.object + ")",
             "has " + std::to_string(p.decided.size()) + " views, the settings " +
                 std::to_string(views));
      ++placements;
      for (int v = 0; v < views; ++v)
        if (p.decided[static_cast<size_t>(v)]) report.decided_share[static_cast<size_t>(v)] += 1;
      const bool second = i >= n;
      const bool any = std::find(p.decided.begin(), p.decided.end(), true) != p.decided.end();
      (second ? report.second_decided : report.first_decided) += any ? 1 : 0;
      if (second) ++visits;
      std::vector<double> ee(names.size(), 0.0);
      ee[0] = OrderEe(Cyclic(0, views), p.decided);
      for (int s = 0; s < views; ++s) ee[1] += OrderEe(Cyclic(s, views), p.decided) / views;
      for (int g = 0; g < groups; ++g)
        ee[2] += OrderEe(Cyclic(g * per_group, views), p.decided) / groups;
      ee[3] = SequentialObservationEe(p.decided, groups, per_group);
      ee[6] = any ? 1.0 : 0.0;
      // KR: a first visit is new (SE). A second visit starts from its first visit's best group
      // (a recognised revisit whose entry decided; otherwise as new).
      ee[4] = ee[5] = ee[0];
      if (second) {
        const PlacementProfile& first = run.placements[i - n];
        const bool first_any =
            std::find(first.decided.begin(), first.decided.end(), true) != first.decided.end();
        if (first_any) {
          const int stored = SequentialBestGroup(first, groups, per_group);
          const int turned =
              ToWorldGroup(ToObjectFrameGroup(stored, first.t1_axis_degrees, viewpoints),
                           p.t1_axis_degrees, viewpoints);
          ee[4] = OrderEe(KnowledgeOrder(groups, per_group, stored), p.decided);
          ee[5] = OrderEe(KnowledgeOrder(groups, per_group, turned), p.decided);
          if (any) {
            ++report.paired;
            report.world_group_hit += GroupDecides(p.decided, stored, per_group) ? 1 : 0;
            report.turned_group_hit += GroupDecides(p.decided, turned, per_group) ? 1 : 0;
            report.first_group_hit += GroupDecides(p.decided, 0, per_group) ? 1 : 0;
          }
        }
      }
      for (size_t k = 0; k < names.size(); ++k)
        (second ? report.strategies[k].second_ee : report.strategies[k].first_ee) += ee[k];
    }
  }
  const double first_visits = placements - visits;
  for (double& s : report.decided_share) s /= std::max(1, placements);
  report.first_decided /= std::max(1.0, first_visits);
  report.second_decided /= std::max(1, visits);
  for (StrategyEe& s : report.strategies) {
    s.first_ee /= std::max(1.0, first_visits);
    s.second_ee /= std::max(1, visits);
  }
  if (report.paired > 0) {
    report.world_group_hit /= report.paired;
    report.turned_group_hit /= report.paired;
    report.first_group_hit /= report.paired;
  }
  return report;
}

nlohmann::json ToJson(const ViewProfileReport& r) {
  nlohmann::json strategies = nlohmann::json::array();
  for (const StrategyEe& s : r.strategies)
    strategies.push_back(
        {{"strategy", s.name}, {"first_ee", s.first_ee}, {"second_ee", s.second_ee}});
  return {{"runs", r.runs},
          {"objects", r.objects},
          {"decided_share", r.decided_share},
          {"first_decided", r.first_decided},
          {"second_decided", r.second_decided},
          {"strategies", strategies},
          {"paired", r.paired},
          {"world_group_hit", r.world_group_hit},
          {"turned_group_hit", r.turned_group_hit},
          {"first_group_hit", r.first_group_hit}};
}

std::string FormatViewProfileReport(const ViewProfileReport& r) {
  std::string out;
  char line[256];
  std::snprintf(line, sizeof(line),
                "%d objects x 2 visits x %d runs; some view decides on %.1f %% of first visits, "
                "%.1f %% of second visits\n\n",
                r.objects, r.runs, 100 * r.first_decided, 100 * r.second_decided);
  out += line;
  out += "| view |";
  for (size_t v = 0; v < r.decided_share.size(); ++v) out += " t" + std::to_string(v + 1) + " |";
  out += "\n|---|";
  for (size_t v = 0; v < r.decided_share.size(); ++v) out += "---|";
  out += "\n| decides |";
  for (double s : r.decided_share) {
    std::snprintf(line, sizeof(line), " %.0f %% |", 100 * s);
    out += line;
  }
  out += "\n\n| strategy | first-visit EE | second-visit EE |\n|---|---|---|\n";
  for (const StrategyEe& s : r.strategies) {
    std::snprintf(line, sizeof(line), "| %s | %.3f | %.3f |\n", s.name.c_str(), s.first_ee,
                  s.second_ee);
    out += line;
  }
  std::snprintf(line, sizeof(line),
                "\nsecond visits that decide, first visit decided (%d): the stored group holds a "
                "deciding view on %.1f %%, turned with the object %.1f %%, o1 %.1f %%\n",
                r.paired, 100 * r.world_group_hit, 100 * r.turned_group_hit,
                100 * r.first_group_hit);
  out += line;
  return out;
}

}  // namespace eta
