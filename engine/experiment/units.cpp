#include "engine/experiment/units.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "engine/core/error.hpp"
#include "engine/core/files.hpp"
#include "engine/core/strings.hpp"
#include "engine/experiment/bar_chart.hpp"

namespace eta {
namespace fs = std::filesystem;

std::vector<uint64_t> ParseSeeds(const std::string& text, const std::string& flag) {
  std::vector<uint64_t> seeds;
  size_t start = 0;
  try {
    while (start <= text.size()) {
      const size_t comma = text.find(',', start);
      const std::string part =
          text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
      const size_t dash = part.find('-');
      if (dash == std::string::npos) {
        seeds.push_back(std::stoull(part));
      } else {
        const uint64_t first = std::stoull(part.substr(0, dash));
        const uint64_t last = std::stoull(part.substr(dash + 1));
        if (last < first || last - first > 10000) throw std::invalid_argument("range");
        for (uint64_t s = first; s <= last; ++s) seeds.push_back(s);
      }
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
  } catch (const std::exception&) {
    Fail(ErrorKind::kInvalid, flag, "expected seeds like 0, 0-9 or 0,3,5; got '" + text + "'");
  }
  if (seeds.empty()) Fail(ErrorKind::kInvalid, flag, "no seeds given");
  return seeds;
}

std::vector<DomainSetting> ParseSettingList(const std::string& text) {
  if (text == "both") return {DomainSetting::kCrossDomain, DomainSetting::kSameDomain};
  std::vector<DomainSetting> settings;
  for (const auto& s : SplitList(text)) {
    if (s != "cross-domain" && s != "same-domain") {
      Fail(ErrorKind::kInvalid, "--setting",
           "expected cross-domain, same-domain or both; got '" + s + "'");
    }
    settings.push_back(ParseDomainSetting(s, "--setting"));
  }
  if (settings.empty()) Fail(ErrorKind::kInvalid, "--setting", "no setting given");
  return settings;
}

std::vector<Method> ParseMethodList(const std::string& text, const std::string& flag) {
  std::vector<Method> methods;
  for (const auto& m : SplitList(text)) methods.push_back(ParseMethod(m, flag));
  return methods.empty() ? TableMethods() : methods;
}

std::vector<BenchUnit> ExpandUnits(const UnitRequest& request) {
  std::vector<BenchUnit> units;
  for (const auto& setting : request.settings) {
    for (const uint64_t seed : request.seeds) {
      for (const auto& method : request.methods) {
        const std::vector<std::string> values =
            request.values.empty() ? std::vector<std::string>{""} : request.values;
        for (const auto& value : values) {
          BenchUnit unit;
          unit.kind = request.kind;
          unit.setting = setting;
          unit.method = method;
          unit.value = value;
          unit.seed = seed;
          unit.objects = request.objects;
          unit.validation = request.validation;
          units.push_back(unit);
        }
      }
    }
  }
  return units;
}

UnitRequest AblationRequest(const std::string& kind, const std::optional<std::string>& settings,
                            const std::vector<uint64_t>& seeds, int objects,
                            const std::optional<std::string>& values) {
  UnitRequest request;
  request.seeds = seeds;
  request.objects = objects;
  request.kind = ParseExperimentKind(kind, "--kind");
  switch (request.kind) {
    case ExperimentKind::kStrategies:
      request.settings = ParseSettingList(settings.value_or("cross-domain"));
      request.methods = {Method::kEtaMulti};
      request.values = {"SE", "RV", "RO", "SO", "KR"};
      break;
    case ExperimentKind::kEpsilon:
      request.settings = ParseSettingList(settings.value_or("both"));
      request.methods = {Method::kEtaMulti};
      request.values = {"3", "4", "5"};
      break;
    case ExperimentKind::kRevisit:
      request.settings = ParseSettingList(settings.value_or("both"));
      request.methods = {Method::kEtaSingle, Method::kEtaMulti};
      break;
    case ExperimentKind::kWidth:
      request.settings = ParseSettingList(settings.value_or("cross-domain"));
      request.methods = {Method::kEtaMulti};
      request.values = {"ggcnn", "opening", "gripper"};
      break;
    case ExperimentKind::kAdaptation:
      // On validation objects only (docs/method.md §7): the defaults are chosen here.
      request.settings = ParseSettingList(settings.value_or("cross-domain"));
      request.methods = {Method::kEtaMulti, Method::kEtaOracle};
      request.values = DefaultAdaptationSweep();
      request.validation = true;
      break;
    case ExperimentKind::kTable:
      Fail(ErrorKind::kInvalid, "--kind",
           "expected strategies, epsilon, revisit, width or adaptation; got 'table'");
  }
  if (values) request.values = SplitList(*values);
  return request;
}

const std::vector<std::string>& DefaultAdaptationSweep() {
  // trainable/lr/steps/replay/labels/guard/negatives: every row changes one thing from the
  // second (the centre of the sweep); "none" is the frozen network on the same sequence. The
  // defaults it chose are in docs/results.md, "Adaptation sweep".
  static const std::vector<std::string> values = {
      "none",
      "decoder/1e-3/10/2/10/0.1/off-object",
      "heads/1e-3/10/2/10/0.1/off-object",
      "all/3e-4/10/2/10/0.1/off-object",
      "biases/1e-3/10/2/10/0.1/off-object",
      "decoder/3e-3/10/2/10/0.1/off-object",
      "decoder/1e-3/30/2/10/0.1/off-object",
      "decoder/1e-3/10/0/10/-1/off-object",
      "decoder/1e-3/10/8/10/0.1/off-object",
      "decoder/1e-3/10/2/1/0.1/off-object",
      "decoder/1e-3/10/2/10/-1/off-object",
      "decoder/1e-3/10/2/10/0.1/everywhere",
  };
  return values;
}

Shard ParseShard(const std::string& text) {
  Shard shard;
  const size_t slash = text.find('/');
  try {
    if (slash == std::string::npos) throw std::invalid_argument("no slash");
    shard.index = std::stoi(text.substr(0, slash));
    shard.count = std::stoi(text.substr(slash + 1));
  } catch (const std::exception&) {
    Fail(ErrorKind::kInvalid, "--shard", "expected I/N (e.g. 0/4); got '" + text + "'");
  }
  if (shard.count < 1 || shard.index < 0 || shard.index >= shard.count) {
    Fail(ErrorKind::kInvalid, "--shard", "need 0 <= I < N; got '" + text + "'");
  }
  return shard;
}

std::vector<UnitResult> RunUnits(const std::vector<BenchUnit>& units, const Shard& shard,
                                 const fs::path& out, const UnitRunner& run) {
  std::set<std::string> ids;
  for (const auto& unit : units) {
    if (!ids.insert(unit.id()).second) {
      Fail(ErrorKind::kInvalid, unit.id(), "the same unit is listed twice");
    }
  }
  std::vector<UnitResult> results;
  int owned = 0;
  for (size_t i = 0; i < units.size(); ++i) owned += shard.Owns(i) ? 1 : 0;
  int number = 0;
  for (size_t i = 0; i < units.size(); ++i) {
    if (!shard.Owns(i)) continue;
    ++number;
    if (auto done = ReadUnitResult(out, units[i])) {
      std::fprintf(stderr, "unit %d/%d %s: finished earlier, skipped\n", number, owned,
                   units[i].id().c_str());
      results.push_back(*done);
      continue;
    }
    UnitResult result = run(units[i], number, owned);
    result.unit = units[i];
    WriteUnitResult(out, result);
    results.push_back(std::move(result));
  }
  return results;
}

namespace {

std::string Label(const SummaryRow& row) {
  if (row.value.empty()) return Label(row.method);
  if (row.kind == ExperimentKind::kAdaptation)
    return std::string(ToString(row.method)) + " " + row.value;
  return row.value;
}

void PlotMainTable(const std::vector<SummaryRow>& rows, const fs::path& out) {
  BarChart chart;
  chart.title = "Rectangle-metric accuracy by method and setting";
  chart.y_label = "accuracy";
  std::vector<Method> methods;
  for (const auto& r : rows) {
    if (r.kind != ExperimentKind::kTable) continue;
    if (std::find(chart.groups.begin(), chart.groups.end(), ToString(r.setting)) ==
        chart.groups.end()) {
      chart.groups.push_back(ToString(r.setting));
    }
    if (std::find(methods.begin(), methods.end(), r.method) == methods.end()) {
      methods.push_back(r.method);
    }
  }
  if (chart.groups.empty()) return;
  for (const auto& m : methods) {
    chart.series.push_back(ToString(m));
    chart.values.emplace_back(chart.groups.size(), NAN);
    chart.errors.emplace_back(chart.groups.size(), 0.0);
  }
  for (const auto& r : rows) {
    if (r.kind != ExperimentKind::kTable) continue;
    const size_t s = std::find(methods.begin(), methods.end(), r.method) - methods.begin();
    const size_t g = std::find(chart.groups.begin(), chart.groups.end(), ToString(r.setting)) -
                     chart.groups.begin();
    chart.values[s][g] = r.accuracy_mean;
    chart.errors[s][g] = r.accuracy_std;
  }
  WriteBarChart(chart, out / "methods.png");
}

void PlotAblation(const std::vector<SummaryRow>& rows, ExperimentKind kind,
                  const std::string& title, bool ee, const fs::path& png) {
  BarChart chart;
  chart.title = title;
  chart.y_label = ee ? "execution efficiency (1/SG)" : "accuracy";
  std::vector<DomainSetting> settings;
  for (const auto& r : rows) {
    if (r.kind != kind) continue;
    if (std::find(chart.groups.begin(), chart.groups.end(), Label(r)) == chart.groups.end()) {
      chart.groups.push_back(Label(r));
    }
    if (std::find(settings.begin(), settings.end(), r.setting) == settings.end()) {
      settings.push_back(r.setting);
    }
  }
  if (chart.groups.empty()) return;
  chart.percent = !ee;
  for (const auto& s : settings) {
    chart.series.push_back(ToString(s));
    chart.values.emplace_back(chart.groups.size(), NAN);
    chart.errors.emplace_back(chart.groups.size(), 0.0);
  }
  for (const auto& r : rows) {
    if (r.kind != kind) continue;
    const size_t s = std::find(settings.begin(), settings.end(), r.setting) - settings.begin();
    const size_t g =
        std::find(chart.groups.begin(), chart.groups.end(), Label(r)) - chart.groups.begin();
    chart.values[s][g] = ee ? r.ee_mean : r.accuracy_mean;
    chart.errors[s][g] = ee ? r.ee_std : r.accuracy_std;
  }
  WriteBarChart(chart, png);
}

// Strategies: EE per strategy on first and second visits, and, when the run holds at most six
// objects (the paper's figure: tape, apple, comb, knife), EE per object and strategy per visit.
void PlotStrategies(const std::vector<SummaryRow>& rows, const fs::path& out) {
  std::vector<const SummaryRow*> strategies;
  for (const auto& r : rows)
    if (r.kind == ExperimentKind::kStrategies) strategies.push_back(&r);
  if (strategies.empty()) return;
  BarChart visits;
  visits.title = "Execution efficiency per start strategy, first and second visit";
  visits.y_label = "execution efficiency (1/SG)";
  visits.percent = false;
  visits.series = {"first visit", "second visit"};
  visits.values.resize(2);
  for (const SummaryRow* r : strategies) {
    visits.groups.push_back(std::string(ToString(r->setting)) + " " + r->value);
    visits.values[0].push_back(r->first_ee);
    visits.values[1].push_back(r->second_ee);
  }
  WriteBarChart(visits, out / "strategies_visits_ee.png");
  const auto& objects = strategies.front()->object_ee;
  if (objects.empty() || objects.size() > 6) return;
  for (int visit = 1; visit <= 2; ++visit) {
    BarChart chart;
    chart.title = std::string("EE per object and start strategy, ") +
                  (visit == 1 ? "first" : "second") + " visit";
    chart.y_label = "execution efficiency (1/SG)";
    chart.percent = false;
    std::vector<std::string> order;  // the sequence order, as the first row's objects met it
    for (const auto& name : {"adhesive_tape", "fuji_apple", "comb", "knife"})
      if (objects.count(name)) order.push_back(name);
    for (const auto& [name, ee] : objects)
      if (std::find(order.begin(), order.end(), name) == order.end()) order.push_back(name);
    chart.groups = order;
    for (const SummaryRow* r : strategies) {
      chart.series.push_back(r->value);
      const auto& ee = visit == 1 ? r->object_ee : r->object_ee_second;
      std::vector<double> values;
      for (const auto& name : order) values.push_back(ee.count(name) ? ee.at(name) : NAN);
      chart.values.push_back(values);
    }
    WriteBarChart(chart, out / (visit == 1 ? "strategies_objects_first.png"
                                           : "strategies_objects_second.png"));
  }
}

void PlotRevisit(const std::vector<SummaryRow>& rows, const fs::path& png) {
  BarChart chart;
  chart.title = "First vs second time the same object is seen";
  chart.y_label = "accuracy";
  chart.series = {"first visit", "second visit"};
  chart.values.resize(2);
  for (const auto& r : rows) {
    if (r.kind != ExperimentKind::kRevisit) continue;
    chart.groups.push_back(std::string(ToString(r.setting)) + " " + ToString(r.method));
    chart.values[0].push_back(r.first_visit_accuracy);
    chart.values[1].push_back(r.second_visit_accuracy);
  }
  if (chart.groups.empty()) return;
  WriteBarChart(chart, png);
}

}  // namespace

std::string WriteOutputs(const std::vector<UnitResult>& results, const fs::path& out) {
  const auto rows = Summarise(results);
  const std::string md = MarkdownTables(rows);
  WriteFileAtomic(out / "units.csv", UnitsCsv(results));
  WriteFileAtomic(out / "objects.csv", ObjectsCsv(results));
  WriteFileAtomic(out / "summary.csv", SummaryCsv(rows));
  WriteFileAtomic(out / "tables.md", md);
  WriteFileAtomic(out / "per_object.md", PerObjectTable(results));
  nlohmann::json json = nlohmann::json::array();
  for (const auto& r : results) json.push_back(ToJson(r));
  WriteFileAtomic(out / "results.json", json.dump(1) + "\n");
  PlotMainTable(rows, out);
  PlotAblation(rows, ExperimentKind::kStrategies, "Accuracy per start strategy", false,
               out / "strategies_accuracy.png");
  PlotAblation(rows, ExperimentKind::kStrategies, "Execution efficiency per start strategy", true,
               out / "strategies_ee.png");
  PlotAblation(rows, ExperimentKind::kEpsilon, "Accuracy per threshold epsilon", false,
               out / "epsilon.png");
  PlotStrategies(rows, out);
  PlotRevisit(rows, out / "revisit.png");
  return md;
}

std::string JsonSummaryLine(const std::vector<UnitResult>& results) {
  nlohmann::json json = nlohmann::json::object();
  for (const auto& r : Summarise(results)) {
    const std::string key = r.kind == ExperimentKind::kTable
                                ? std::string(ToString(r.setting))
                                : std::string(ToString(r.kind)) + ":" + ToString(r.setting);
    const auto round4 = [](double v) { return std::round(v * 1e4) / 1e4; };
    json[key][Label(r)] = {{"accuracy", round4(r.accuracy_mean)},
                           {"accuracy_std", round4(r.accuracy_std)},
                           {"success", round4(r.success_mean)},
                           {"decided", round4(r.decided_mean)},
                           {"ee", round4(r.ee_mean)},
                           {"seeds", r.seeds}};
    // Null when no executed grasp of the row had a correct rectangle.
    const double when_correct = r.success_when_correct();
    json[key][Label(r)]["success_when_correct"] =
        when_correct < 0 ? nlohmann::json(nullptr) : nlohmann::json(round4(when_correct));
    if (r.kind == ExperimentKind::kRevisit || r.kind == ExperimentKind::kStrategies) {
      auto& line = json[key][Label(r)];
      const auto share = [&](double v) {
        return v < 0 ? nlohmann::json(nullptr) : nlohmann::json(round4(v));
      };
      line["first_accuracy"] = round4(r.first_visit_accuracy);
      line["second_accuracy"] = round4(r.second_visit_accuracy);
      line["first_accuracy_before"] = round4(r.first_visit_before);
      line["second_accuracy_before"] = round4(r.second_visit_before);
      line["first_ee"] = round4(r.first_ee);
      line["second_ee"] = round4(r.second_ee);
      line["recognised"] = round4(r.recognised);
      line["false_match"] = round4(r.false_match);
      line["same_category"] = round4(r.same_category);
      line["second_success"] = round4(r.second_success);
      line["opnet_second_hit"] = share(r.opnet_second_hit);
      line["opnet_category_hit"] = share(r.opnet_category_hit);
      line["first_group_second_hit"] = share(r.first_group_second_hit);
    }
  }
  return json.dump();
}

}  // namespace eta
