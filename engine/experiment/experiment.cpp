#include "engine/experiment/experiment.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <map>
#include <system_error>
#include <tuple>

#include "engine/core/error.hpp"
#include "engine/core/files.hpp"

namespace eta {
namespace fs = std::filesystem;
namespace {

// Fixed formatting so that the same results always give the same bytes.
std::string Fixed(double value, int decimals = 4) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.*f", decimals, std::isfinite(value) ? value : 0.0);
  return buffer;
}

std::string Percent(double fraction) { return Fixed(100.0 * fraction, 2) + " %"; }

template <typename T>
T Field(const nlohmann::json& json, const char* key, const std::string& context) {
  if (!json.is_object() || !json.contains(key)) {
    Fail(ErrorKind::kParse, context, std::string("missing field '") + key + "'");
  }
  try {
    return json.at(key).get<T>();
  } catch (const nlohmann::json::exception& e) {
    Fail(ErrorKind::kParse, context,
         std::string("field '") + key + "' has the wrong type: " + e.what());
  }
}

template <typename T>
T FieldOr(const nlohmann::json& json, const char* key, T fallback, const std::string& context) {
  return json.contains(key) ? Field<T>(json, key, context) : fallback;
}

double Mean(const std::vector<double>& values) {
  if (values.empty()) return 0.0;
  double sum = 0.0;
  for (double v : values) sum += v;
  return sum / static_cast<double>(values.size());
}

// 2: accuracy is the network's top-1 on the evaluation views (docs/method.md §8); results of
// format 1 (accuracy = the executed grasp) are not comparable and are refused.
constexpr int kResultFormatVersion = 3;  // 3: grasp_result, planar execution

template <typename Enum, size_t N>
Enum ParseName(const std::string& text, const std::string& what,
               const std::array<std::pair<Enum, const char*>, N>& names) {
  std::string expected;
  for (const auto& [value, name] : names) {
    if (text == name) return value;
    expected += (expected.empty() ? "" : ", ") + std::string(name);
  }
  Fail(ErrorKind::kInvalid, what, "expected one of " + expected + "; got '" + text + "'");
}

template <typename Enum, size_t N>
const char* NameOf(Enum value, const std::array<std::pair<Enum, const char*>, N>& names) {
  for (const auto& [v, name] : names) {
    if (v == value) return name;
  }
  return "?";
}

constexpr std::array<std::pair<ExperimentKind, const char*>, 6> kKindNames = {{
    {ExperimentKind::kTable, "table"},
    {ExperimentKind::kStrategies, "strategies"},
    {ExperimentKind::kEpsilon, "epsilon"},
    {ExperimentKind::kRevisit, "revisit"},
    {ExperimentKind::kWidth, "width"},
    {ExperimentKind::kAdaptation, "adaptation"},
}};
constexpr std::array<std::pair<DomainSetting, const char*>, 2> kSettingNames = {{
    {DomainSetting::kCrossDomain, "cross-domain"},
    {DomainSetting::kSameDomain, "same-domain"},
}};
constexpr std::array<std::pair<Method, const char*>, 5> kMethodNames = {{
    {Method::kBaseline, "baseline"},
    {Method::kFinetuneGt, "finetune-gt"},
    {Method::kEtaSingle, "eta-single"},
    {Method::kEtaMulti, "eta-multi"},
    {Method::kEtaOracle, "eta-oracle"},
}};

}  // namespace

const char* ToString(ExperimentKind kind) { return NameOf(kind, kKindNames); }
const char* ToString(DomainSetting setting) { return NameOf(setting, kSettingNames); }
const char* ToString(Method method) { return NameOf(method, kMethodNames); }
ExperimentKind ParseExperimentKind(const std::string& text, const std::string& what) {
  return ParseName(text, what, kKindNames);
}
DomainSetting ParseDomainSetting(const std::string& text, const std::string& what) {
  return ParseName(text, what, kSettingNames);
}
Method ParseMethod(const std::string& text, const std::string& what) {
  return ParseName(text, what, kMethodNames);
}

const std::vector<Method>& TableMethods() {
  static const std::vector<Method> methods = {Method::kBaseline, Method::kFinetuneGt,
                                              Method::kEtaSingle, Method::kEtaMulti};
  return methods;
}

std::string Label(Method method) {
  return method == Method::kEtaOracle ? std::string(ToString(method)) + " (diagnostic)"
                                      : std::string(ToString(method));
}

std::string BenchUnit::id() const {
  std::string id = std::string(ToString(kind)) + "_" + ToString(setting) + "_" + ToString(method);
  if (validation) id += "_val";
  if (!value.empty()) id += "_" + value;
  id += "_s" + std::to_string(seed);
  for (char& c : id) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_' && c != '.') c = '-';
  }
  return id;
}

nlohmann::json ToJson(const BenchUnit& unit) {
  return {{"kind", ToString(unit.kind)},
          {"setting", ToString(unit.setting)},
          {"method", ToString(unit.method)},
          {"value", unit.value},
          {"seed", unit.seed},
          {"objects", unit.objects},
          {"validation", unit.validation}};
}

BenchUnit BenchUnitFromJson(const nlohmann::json& json, const std::string& context) {
  BenchUnit unit;
  unit.kind = ParseExperimentKind(Field<std::string>(json, "kind", context), context + ": kind");
  unit.setting =
      ParseDomainSetting(Field<std::string>(json, "setting", context), context + ": setting");
  unit.method = ParseMethod(Field<std::string>(json, "method", context), context + ": method");
  unit.value = FieldOr<std::string>(json, "value", "", context);
  unit.seed = Field<uint64_t>(json, "seed", context);
  unit.objects = Field<int>(json, "objects", context);
  unit.validation = FieldOr<bool>(json, "validation", false, context);
  return unit;
}

nlohmann::json ToJson(const ObjectOutcome& o) {
  return {{"object", o.object},
          {"category", o.category},
          {"visit", o.visit},
          {"eval_views", o.eval_views},
          {"correct", o.correct},
          {"correct_before", o.correct_before},
          {"top1_changed", o.top1_changed},
          {"truth_rectangles", o.truth_rectangles},
          {"rect_correct", o.rect_correct},
          {"success", o.success},
          {"grasp_result", ToString(o.grasp_result)},
          {"decided", o.decided},
          {"steps", o.steps},
          {"ee", o.ee},
          {"retrieval", o.retrieval},
          {"similarity", o.similarity},
          {"retrieved_object", o.retrieved_object},
          {"retrieved_category", o.retrieved_category},
          {"predicted_group", o.predicted_group},
          {"grasp_group", o.grasp_group},
          {"adapted", o.adapted},
          {"adapt_loss_before", o.adapt_loss_before},
          {"adapt_loss_after", o.adapt_loss_after},
          {"adapt_rolled_back", o.adapt_rolled_back},
          {"pseudo_labels", o.pseudo_labels},
          {"pseudo_labels_correct", o.pseudo_labels_correct},
          {"adapt_ms", o.adapt_ms},
          {"start_network", o.start_network},
          {"correct_end", o.correct_end}};
}

ObjectOutcome ObjectOutcomeFromJson(const nlohmann::json& json, const std::string& context) {
  ObjectOutcome o;
  o.object = Field<std::string>(json, "object", context);
  o.category = FieldOr<std::string>(json, "category", "", context);
  o.visit = FieldOr<int>(json, "visit", 1, context);
  o.eval_views = Field<int>(json, "eval_views", context);
  o.correct = Field<int>(json, "correct", context);
  o.correct_before = FieldOr<int>(json, "correct_before", 0, context);
  o.top1_changed = FieldOr<bool>(json, "top1_changed", false, context);
  o.truth_rectangles = FieldOr<int>(json, "truth_rectangles", 0, context);
  o.rect_correct = Field<bool>(json, "rect_correct", context);
  o.success = Field<bool>(json, "success", context);
  o.grasp_result = ParseGraspResult(Field<std::string>(json, "grasp_result", context),
                                    context + ".grasp_result");
  o.decided = FieldOr<bool>(json, "decided", false, context);
  o.steps = FieldOr<int>(json, "steps", 0, context);
  o.ee = FieldOr<double>(json, "ee", 0.0, context);
  o.retrieval = FieldOr<std::string>(json, "retrieval", "", context);
  o.similarity = FieldOr<double>(json, "similarity", 0.0, context);
  o.predicted_group = FieldOr<int>(json, "predicted_group", -1, context);
  o.grasp_group = FieldOr<int>(json, "grasp_group", -1, context);
  o.adapted = FieldOr<bool>(json, "adapted", false, context);
  o.adapt_loss_before = FieldOr<double>(json, "adapt_loss_before", 0.0, context);
  o.adapt_loss_after = FieldOr<double>(json, "adapt_loss_after", 0.0, context);
  o.adapt_rolled_back = FieldOr<bool>(json, "adapt_rolled_back", false, context);
  o.pseudo_labels = FieldOr<int>(json, "pseudo_labels", 0, context);
  o.pseudo_labels_correct = FieldOr<int>(json, "pseudo_labels_correct", 0, context);
  o.adapt_ms = FieldOr<double>(json, "adapt_ms", 0.0, context);
  o.start_network = FieldOr<std::string>(json, "start_network", "", context);
  o.retrieved_object = FieldOr<std::string>(json, "retrieved_object", "", context);
  o.retrieved_category = FieldOr<std::string>(json, "retrieved_category", "", context);
  o.correct_end = FieldOr<int>(json, "correct_end", -1, context);
  if (o.eval_views < 0 || o.correct < 0 || o.correct > o.eval_views ||
      o.correct_before > o.eval_views) {
    Fail(ErrorKind::kParse, context, "need 0 <= correct, correct_before <= eval_views");
  }
  return o;
}

namespace {

template <typename Value>
double Fraction(const std::vector<ObjectOutcome>& objects, Value value) {
  if (objects.empty()) return 0.0;
  double sum = 0.0;
  for (const auto& o : objects) sum += value(o);
  return sum / static_cast<double>(objects.size());
}

// `first`: skip that many objects; `visit` > 0: only the objects of that visit.
double ViewAccuracy(const std::vector<ObjectOutcome>& objects, bool before, int first = 0,
                    int visit = 0) {
  int views = 0, correct = 0;
  for (size_t i = static_cast<size_t>(first); i < objects.size(); ++i) {
    if (visit > 0 && objects[i].visit != visit) continue;
    views += objects[i].eval_views;
    correct += before ? objects[i].correct_before : objects[i].correct;
  }
  return views == 0 ? 0.0 : static_cast<double>(correct) / views;
}

}  // namespace

double UnitResult::accuracy() const { return ViewAccuracy(objects, false); }
double UnitResult::accuracy_before() const { return ViewAccuracy(objects, true); }
double UnitResult::transfer() const { return ViewAccuracy(objects, true, 1, 1); }

double UnitResult::accuracy_before_at_visit(int visit) const {
  return ViewAccuracy(objects, true, 0, visit);
}

namespace {

// Share of the outcomes of `visit` for which `count` holds (0 when there are none).
template <typename Count>
double VisitShare(const std::vector<ObjectOutcome>& objects, int visit, Count count) {
  int n = 0;
  double sum = 0;
  for (const auto& o : objects) {
    if (o.visit != visit) continue;
    ++n;
    sum += count(o);
  }
  return n == 0 ? 0.0 : sum / n;
}

}  // namespace

double UnitResult::ee_at_visit(int visit) const {
  return VisitShare(objects, visit, [](const ObjectOutcome& o) { return o.ee; });
}
double UnitResult::success_at_visit(int visit) const {
  return VisitShare(objects, visit, [](const ObjectOutcome& o) { return o.success ? 1.0 : 0.0; });
}
double UnitResult::recognised() const {
  return VisitShare(objects, 2, [](const ObjectOutcome& o) {
    return o.retrieval == "matched" && o.retrieved_object == o.object ? 1.0 : 0.0;
  });
}
double UnitResult::false_match() const {
  return VisitShare(objects, 1, [](const ObjectOutcome& o) {
    return o.retrieval == "matched" && o.retrieved_object != o.object ? 1.0 : 0.0;
  });
}
double UnitResult::same_category_match() const {
  return VisitShare(objects, 1, [](const ObjectOutcome& o) {
    return o.retrieval == "matched" && o.retrieved_object != o.object &&
                   o.retrieved_category == o.category
               ? 1.0
               : 0.0;
  });
}

namespace {

// Among the outcomes `counted` selects, the share whose `start` group is the deciding group.
template <typename Counted, typename Start>
double GroupHit(const std::vector<ObjectOutcome>& objects, Counted counted, Start start) {
  int n = 0, hits = 0;
  for (const auto& o : objects) {
    if (!o.decided || o.grasp_group < 0 || !counted(o)) continue;
    ++n;
    hits += start(o) == o.grasp_group ? 1 : 0;
  }
  return n == 0 ? -1.0 : static_cast<double>(hits) / n;
}

bool RecognisedSecond(const ObjectOutcome& o) {
  return o.visit == 2 && o.retrieval == "matched" && o.retrieved_object == o.object;
}

}  // namespace

double UnitResult::opnet_second_hit() const {
  return GroupHit(objects, RecognisedSecond,
                  [](const ObjectOutcome& o) { return o.predicted_group; });
}
double UnitResult::opnet_category_hit() const {
  return GroupHit(
      objects,
      [](const ObjectOutcome& o) {
        return o.visit == 1 && o.retrieval == "matched" && o.retrieved_object != o.object &&
               o.retrieved_category == o.category;
      },
      [](const ObjectOutcome& o) { return o.predicted_group; });
}
double UnitResult::first_group_second_hit() const {
  return GroupHit(objects, RecognisedSecond, [](const ObjectOutcome&) { return 0; });
}

double UnitResult::end_accuracy() const {
  int views = 0, correct = 0;
  for (const auto& o : objects) {
    if (o.visit != 1 || o.correct_end < 0) continue;
    views += std::min(1, o.eval_views);
    correct += o.correct_end;
  }
  return views == 0 ? -1.0 : static_cast<double>(correct) / views;
}

double UnitResult::success() const {
  return Fraction(objects, [](const ObjectOutcome& o) { return o.success ? 1.0 : 0.0; });
}

double UnitResult::mean_ee() const {
  return Fraction(objects, [](const ObjectOutcome& o) { return o.ee; });
}
double UnitResult::decided() const {
  return Fraction(objects, [](const ObjectOutcome& o) { return o.decided ? 1.0 : 0.0; });
}
double UnitResult::executed_correct() const {
  return Fraction(objects, [](const ObjectOutcome& o) { return o.rect_correct ? 1.0 : 0.0; });
}
double UnitResult::changed() const {
  return Fraction(objects, [](const ObjectOutcome& o) { return o.top1_changed ? 1.0 : 0.0; });
}
double UnitResult::adapted() const {
  return Fraction(objects, [](const ObjectOutcome& o) { return o.adapted ? 1.0 : 0.0; });
}
double UnitResult::pseudo_label_precision() const {
  int labels = 0, correct = 0;
  for (const auto& o : objects) {
    labels += o.pseudo_labels;
    correct += o.pseudo_labels_correct;
  }
  return labels == 0 ? 0.0 : static_cast<double>(correct) / labels;
}
double UnitResult::mean_adapt_ms() const {
  return Fraction(objects, [](const ObjectOutcome& o) { return o.adapt_ms; });
}

double UnitResult::accuracy_at_visit(int visit) const {
  int views = 0, correct = 0;
  for (const auto& o : objects) {
    if (o.visit != visit) continue;
    views += o.eval_views;
    correct += o.correct;
  }
  return views == 0 ? 0.0 : static_cast<double>(correct) / views;
}

nlohmann::json ToJson(const UnitResult& result) {
  nlohmann::json objects = nlohmann::json::array();
  for (const auto& o : result.objects) objects.push_back(ToJson(o));
  return {{"format", "eta-bench-unit"},
          {"version", kResultFormatVersion},
          {"unit", ToJson(result.unit)},
          {"objects", objects},
          {"source_accuracy_before", result.source_accuracy_before},
          {"source_accuracy_after", result.source_accuracy_after},
          {"seconds", result.seconds}};
}

UnitResult UnitResultFromJson(const nlohmann::json& json, const std::string& context) {
  if (FieldOr<std::string>(json, "format", "", context) != "eta-bench-unit") {
    Fail(ErrorKind::kParse, context, "not a benchmark unit result (format != eta-bench-unit)");
  }
  const int version = Field<int>(json, "version", context);
  if (version > kResultFormatVersion) {
    Fail(ErrorKind::kUnsupported, context,
         "unit result format version " + std::to_string(version) + " is newer than this build (" +
             std::to_string(kResultFormatVersion) + ")");
  }
  if (version < kResultFormatVersion) {
    Fail(ErrorKind::kUnsupported, context,
         "unit result format version " + std::to_string(version) +
             " scored the executed grasp, not the network's top-1 (version " +
             std::to_string(kResultFormatVersion) + "); run the unit again into a new --out");
  }
  UnitResult result;
  result.unit = BenchUnitFromJson(Field<nlohmann::json>(json, "unit", context), context + ": unit");
  const auto objects = Field<nlohmann::json>(json, "objects", context);
  if (!objects.is_array()) Fail(ErrorKind::kParse, context, "'objects' must be an array");
  for (size_t i = 0; i < objects.size(); ++i) {
    result.objects.push_back(
        ObjectOutcomeFromJson(objects[i], context + ": objects[" + std::to_string(i) + "]"));
  }
  result.source_accuracy_before = FieldOr<double>(json, "source_accuracy_before", -1.0, context);
  result.source_accuracy_after = FieldOr<double>(json, "source_accuracy_after", -1.0, context);
  result.seconds = FieldOr<double>(json, "seconds", 0.0, context);
  return result;
}

fs::path UnitResultPath(const fs::path& dir, const BenchUnit& unit) {
  return dir / "units" / (unit.id() + ".json");
}

void WriteUnitResult(const fs::path& dir, const UnitResult& result) {
  WriteFileAtomic(UnitResultPath(dir, result.unit), ToJson(result).dump(1) + "\n");
}

std::optional<UnitResult> ReadUnitResult(const fs::path& dir, const BenchUnit& unit) {
  const fs::path path = UnitResultPath(dir, unit);
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return std::nullopt;
  nlohmann::json json;
  try {
    json = nlohmann::json::parse(ReadFile(path));
  } catch (const nlohmann::json::exception& e) {
    Fail(ErrorKind::kParse, path.string(), std::string("corrupt unit result: ") + e.what());
  }
  UnitResult result = UnitResultFromJson(json, path.string());
  if (result.unit.id() != unit.id()) {
    Fail(ErrorKind::kInvalid, path.string(),
         "holds unit " + result.unit.id() + ", expected " + unit.id());
  }
  return result;
}

std::vector<UnitResult> ReadAllUnitResults(const fs::path& dir) {
  const fs::path units = dir / "units";
  std::error_code ec;
  if (!fs::is_directory(units, ec)) {
    Fail(ErrorKind::kNotFound, units.string(), "no benchmark unit results (expected DIR/units/)");
  }
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(units)) {
    if (entry.is_regular_file() && entry.path().extension() == ".json")
      files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  std::vector<UnitResult> results;
  for (const auto& file : files) {
    nlohmann::json json;
    try {
      json = nlohmann::json::parse(ReadFile(file));
    } catch (const nlohmann::json::exception& e) {
      Fail(ErrorKind::kParse, file.string(), std::string("corrupt unit result: ") + e.what());
    }
    results.push_back(UnitResultFromJson(json, file.string()));
  }
  return results;
}

double StdDev(const std::vector<double>& values) {
  if (values.size() < 2) return 0.0;
  const double mean = Mean(values);
  double sum = 0.0;
  for (double v : values) sum += (v - mean) * (v - mean);
  return std::sqrt(sum / static_cast<double>(values.size()));
}

namespace {

int ValueRank(const std::string& value) {
  static const std::vector<std::string> order = {"SE", "RV", "RO", "SO", "KR"};
  const auto it = std::find(order.begin(), order.end(), value);
  return it == order.end() ? static_cast<int>(order.size()) : static_cast<int>(it - order.begin());
}

}  // namespace

std::vector<SummaryRow> Summarise(const std::vector<UnitResult>& results) {
  // Rows ordered by kind, setting and method as the enums list them, then by ablation value.
  using Key = std::tuple<ExperimentKind, DomainSetting, Method, int, std::string>;
  std::map<Key, std::vector<const UnitResult*>> groups;
  for (const auto& r : results) {
    const auto& u = r.unit;
    groups[{u.kind, u.setting, u.method, ValueRank(u.value), u.value}].push_back(&r);
  }
  std::vector<SummaryRow> rows;
  for (const auto& [key, members] : groups) {
    SummaryRow row;
    row.kind = members.front()->unit.kind;
    row.setting = members.front()->unit.setting;
    row.method = members.front()->unit.method;
    row.value = members.front()->unit.value;
    row.seeds = static_cast<int>(members.size());
    row.objects = static_cast<int>(members.front()->objects.size());
    std::vector<double> accuracy, success, ee;
    std::vector<double> source_before, source_after;
    for (const UnitResult* m : members) {
      accuracy.push_back(m->accuracy());
      success.push_back(m->success());
      ee.push_back(m->mean_ee());
      if (m->source_accuracy_before >= 0) source_before.push_back(m->source_accuracy_before);
      if (m->source_accuracy_after >= 0) source_after.push_back(m->source_accuracy_after);
    }
    // The mean over seeds of one per-unit figure.
    const auto mean_of = [&](auto figure) {
      std::vector<double> values;
      for (const UnitResult* m : members) values.push_back(figure(*m));
      return Mean(values);
    };
    row.accuracy_mean = Mean(accuracy);
    row.accuracy_std = StdDev(accuracy);
    row.success_mean = Mean(success);
    row.success_std = StdDev(success);
    row.ee_mean = Mean(ee);
    row.ee_std = StdDev(ee);
    row.decided_mean = mean_of([](const UnitResult& u) { return u.decided(); });
    row.executed_correct_mean = mean_of([](const UnitResult& u) { return u.executed_correct(); });
    row.before_mean = mean_of([](const UnitResult& u) { return u.accuracy_before(); });
    row.transfer_mean = mean_of([](const UnitResult& u) { return u.transfer(); });
    row.changed_mean = mean_of([](const UnitResult& u) { return u.changed(); });
    row.adapted_mean = mean_of([](const UnitResult& u) { return u.adapted(); });
    row.precision_mean = mean_of([](const UnitResult& u) { return u.pseudo_label_precision(); });
    row.adapt_ms_mean = mean_of([](const UnitResult& u) { return u.mean_adapt_ms(); });
    row.first_visit_accuracy = mean_of([](const UnitResult& u) { return u.accuracy_at_visit(1); });
    row.second_visit_accuracy = mean_of([](const UnitResult& u) { return u.accuracy_at_visit(2); });
    row.second_visit_before =
        mean_of([](const UnitResult& u) { return u.accuracy_before_at_visit(2); });
    row.first_visit_before =
        mean_of([](const UnitResult& u) { return u.accuracy_before_at_visit(1); });
    row.first_ee = mean_of([](const UnitResult& u) { return u.ee_at_visit(1); });
    row.second_ee = mean_of([](const UnitResult& u) { return u.ee_at_visit(2); });
    row.first_success = mean_of([](const UnitResult& u) { return u.success_at_visit(1); });
    row.second_success = mean_of([](const UnitResult& u) { return u.success_at_visit(2); });
    row.recognised = mean_of([](const UnitResult& u) { return u.recognised(); });
    row.false_match = mean_of([](const UnitResult& u) { return u.false_match(); });
    row.same_category = mean_of([](const UnitResult& u) { return u.same_category_match(); });
    // Shares over seeds that have such visits (-1 when none has).
    const auto mean_defined = [&](auto figure) {
      std::vector<double> values;
      for (const UnitResult* m : members)
        if (figure(*m) >= 0) values.push_back(figure(*m));
      return values.empty() ? -1.0 : Mean(values);
    };
    row.opnet_second_hit = mean_defined([](const UnitResult& u) { return u.opnet_second_hit(); });
    row.opnet_category_hit =
        mean_defined([](const UnitResult& u) { return u.opnet_category_hit(); });
    row.first_group_second_hit =
        mean_defined([](const UnitResult& u) { return u.first_group_second_hit(); });
    {
      std::vector<double> end;
      for (const UnitResult* m : members)
        if (m->end_accuracy() >= 0) end.push_back(m->end_accuracy());
      if (!end.empty()) row.end_mean = Mean(end);
    }
    if (!source_before.empty()) row.source_before_mean = Mean(source_before);
    if (!source_after.empty()) row.source_after_mean = Mean(source_after);
    std::map<std::string, std::vector<double>> object_correct, object_ee, second_correct, second_ee;
    for (const UnitResult* m : members) {
      for (const auto& o : m->objects) {
        const double correct =
            o.eval_views > 0 ? static_cast<double>(o.correct) / o.eval_views : 0.0;
        (o.visit == 1 ? object_correct : second_correct)[o.object].push_back(correct);
        (o.visit == 1 ? object_ee : second_ee)[o.object].push_back(o.ee);
      }
    }
    for (const auto& [object, values] : second_correct)
      row.object_accuracy_second[object] = Mean(values);
    for (const auto& [object, values] : second_ee) row.object_ee_second[object] = Mean(values);
    for (const UnitResult* m : members) {
      for (const auto& o : m->objects) {
        if (o.grasp_result == GraspResult::kNotExecuted) continue;
        ++row.grasp_results[o.grasp_result];
        if (o.rect_correct && o.grasp_result != GraspResult::kUnreachable) {
          ++row.executed_with_correct_rect;
          if (o.grasp_result == GraspResult::kLifted) ++row.lifted_with_correct_rect;
        }
      }
    }
    for (const auto& [object, values] : object_correct) row.object_accuracy[object] = Mean(values);
    for (const auto& [object, values] : object_ee) row.object_ee[object] = Mean(values);
    rows.push_back(row);
  }
  return rows;
}

std::string UnitsCsv(const std::vector<UnitResult>& results) {
  std::vector<const UnitResult*> sorted;
  for (const auto& r : results) sorted.push_back(&r);
  std::sort(sorted.begin(), sorted.end(),
            [](const UnitResult* a, const UnitResult* b) { return a->unit.id() < b->unit.id(); });
  std::string csv =
      "kind,setting,method,value,seed,objects,accuracy,accuracy_before,decided,ee,"
      "executed_correct,success,top1_changed,source_accuracy_after\n";
  for (const UnitResult* r : sorted) {
    const auto& u = r->unit;
    csv += std::string(ToString(u.kind)) + "," + ToString(u.setting) + "," + ToString(u.method) +
           "," + u.value + "," + std::to_string(u.seed) + "," + std::to_string(r->objects.size()) +
           "," + Fixed(r->accuracy()) + "," + Fixed(r->accuracy_before()) + "," +
           Fixed(r->decided()) + "," + Fixed(r->mean_ee()) + "," + Fixed(r->executed_correct()) +
           "," + Fixed(r->success()) + "," + Fixed(r->changed()) + "," +
           Fixed(r->source_accuracy_after) + "\n";
  }
  return csv;
}

std::string ObjectsCsv(const std::vector<UnitResult>& results) {
  std::vector<const UnitResult*> sorted;
  for (const auto& r : results) sorted.push_back(&r);
  std::sort(sorted.begin(), sorted.end(),
            [](const UnitResult* a, const UnitResult* b) { return a->unit.id() < b->unit.id(); });
  std::string csv =
      "unit,object,category,visit,eval_views,correct,correct_before,top1_changed,truth_rectangles,"
      "rect_correct,success,grasp_result,decided,steps,ee,retrieval,similarity,predicted_group,"
      "adapted,"
      "adapt_loss_before,adapt_loss_after,adapt_rolled_back,pseudo_labels,pseudo_labels_correct\n";
  for (const UnitResult* r : sorted) {
    for (const auto& o : r->objects) {
      csv += r->unit.id() + "," + o.object + "," + o.category + "," + std::to_string(o.visit) +
             "," + std::to_string(o.eval_views) + "," + std::to_string(o.correct) + "," +
             std::to_string(o.correct_before) + "," + (o.top1_changed ? "1" : "0") + "," +
             std::to_string(o.truth_rectangles) + "," + (o.rect_correct ? "1" : "0") + "," +
             (o.success ? "1" : "0") + "," + ToString(o.grasp_result) + "," +
             (o.decided ? "1" : "0") + "," + std::to_string(o.steps) + "," + Fixed(o.ee) + "," +
             o.retrieval + "," + Fixed(o.similarity) + "," + std::to_string(o.predicted_group) +
             "," + (o.adapted ? "1" : "0") + "," + Fixed(o.adapt_loss_before, 6) + "," +
             Fixed(o.adapt_loss_after, 6) + "," + (o.adapt_rolled_back ? "1" : "0") + "," +
             std::to_string(o.pseudo_labels) + "," + std::to_string(o.pseudo_labels_correct) + "\n";
    }
  }
  return csv;
}

std::string SummaryCsv(const std::vector<SummaryRow>& rows) {
  std::string csv =
      "kind,setting,method,value,seeds,objects,accuracy_mean,accuracy_std,success_mean,"
      "success_std,ee_mean,ee_std,decided_mean,executed_correct_mean,first_visit_accuracy,"
      "second_visit_accuracy\n";
  for (const auto& r : rows) {
    csv += std::string(ToString(r.kind)) + "," + ToString(r.setting) + "," + ToString(r.method) +
           "," + r.value + "," + std::to_string(r.seeds) + "," + std::to_string(r.objects) + "," +
           Fixed(r.accuracy_mean) + "," + Fixed(r.accuracy_std) + "," + Fixed(r.success_mean) +
           "," + Fixed(r.success_std) + "," + Fixed(r.ee_mean) + "," + Fixed(r.ee_std) + "," +
           Fixed(r.decided_mean) + "," + Fixed(r.executed_correct_mean) + "," +
           Fixed(r.first_visit_accuracy) + "," + Fixed(r.second_visit_accuracy) + "\n";
  }
  return csv;
}

std::optional<double> PaperAccuracy(DomainSetting setting, Method method) {
  using enum DomainSetting;
  using enum Method;
  static const std::map<std::pair<DomainSetting, Method>, double> paper = {
      {{kCrossDomain, kBaseline}, 0.1852},  {{kCrossDomain, kFinetuneGt}, 0.7037},
      {{kCrossDomain, kEtaSingle}, 0.3333}, {{kCrossDomain, kEtaMulti}, 0.5926},
      {{kSameDomain, kBaseline}, 0.3704},   {{kSameDomain, kFinetuneGt}, 0.7778},
      {{kSameDomain, kEtaSingle}, 0.5556},  {{kSameDomain, kEtaMulti}, 0.6290},
  };
  const auto it = paper.find({setting, method});
  if (it == paper.end()) return std::nullopt;
  return it->second;
}

namespace {

std::string MeanStd(double mean, double std, int seeds, bool percent) {
  std::string text = percent ? Percent(mean) : Fixed(mean, 3);
  if (seeds > 1) text += " ± " + (percent ? Fixed(100.0 * std, 2) : Fixed(std, 3));
  return text;
}

}  // namespace

std::string MarkdownTables(const std::vector<SummaryRow>& rows) {
  std::string md;
  // Main tables.
  std::map<DomainSetting, double> baseline;
  for (const auto& r : rows) {
    if (r.kind == ExperimentKind::kTable && r.method == Method::kBaseline)
      baseline[r.setting] = r.accuracy_mean;
  }
  bool header = false;
  for (const auto& r : rows) {
    if (r.kind != ExperimentKind::kTable) continue;
    if (!header) {
      md +=
          "| setting | method | accuracy (top-1) | Δ vs baseline | decided | EE | executed grasp "
          "correct | grasp success | paper accuracy | objects x seeds |\n"
          "|---|---|---|---|---|---|---|---|---|---|\n";
      header = true;
    }
    const auto paper = PaperAccuracy(r.setting, r.method);
    const auto base = baseline.find(r.setting);
    std::string delta = "—";
    if (base != baseline.end() && r.method != Method::kBaseline) {
      delta = std::string(r.accuracy_mean >= base->second ? "+" : "");
      delta.append(Fixed(100.0 * (r.accuracy_mean - base->second), 2)).append(" pt");
    }
    md += std::string("| ") + ToString(r.setting) + " | " + Label(r.method) + " | " +
          MeanStd(r.accuracy_mean, r.accuracy_std, r.seeds, true) + " | " + delta + " | " +
          Percent(r.decided_mean) + " | " + Fixed(r.ee_mean, 3) + " | " +
          Percent(r.executed_correct_mean) + " | " +
          MeanStd(r.success_mean, r.success_std, r.seeds, true) + " | " +
          (paper ? Percent(*paper) : std::string("—")) + " | " + std::to_string(r.objects) + " x " +
          std::to_string(r.seeds) + " |\n";
  }
  // What the adaptation did, per ETA row of the main tables.
  header = false;
  for (const auto& r : rows) {
    const bool eta = r.method == Method::kEtaSingle || r.method == Method::kEtaMulti ||
                     r.method == Method::kEtaOracle;
    if (r.kind != ExperimentKind::kTable || !eta) continue;
    if (!header) {
      md +=
          "\n| setting | method | top-1 before adapting | after | top-1 changed | adapted | "
          "pseudo-label precision |\n|---|---|---|---|---|---|---|\n";
      header = true;
    }
    md += std::string("| ") + ToString(r.setting) + " | " + Label(r.method) + " | " +
          Percent(r.before_mean) + " | " + Percent(r.accuracy_mean) + " | " +
          Percent(r.changed_mean) + " | " + Percent(r.adapted_mean) + " | " +
          Percent(r.precision_mean) + " |\n";
  }
  // Why grasps fail, per row of the main tables: every executed grasp over every seed.
  header = false;
  for (const auto& r : rows) {
    if (r.kind != ExperimentKind::kTable || r.method == Method::kFinetuneGt) continue;
    if (!header) {
      md +=
          "\n| setting | method | executed | lifted | closed on nothing | touched outside the "
          "friction cone | slipped during the lift | unreachable | success when the rectangle "
          "is correct |\n|---|---|---|---|---|---|---|---|---|\n";
      header = true;
    }
    const auto count = [&](GraspResult result) {
      const auto it = r.grasp_results.find(result);
      return it == r.grasp_results.end() ? 0 : it->second;
    };
    int executed = 0;
    for (const auto& [result, n] : r.grasp_results) executed += n;
    const double when_correct = r.success_when_correct();
    md += std::string("| ") + ToString(r.setting) + " | " + Label(r.method) + " | " +
          std::to_string(executed) + " | " + std::to_string(count(GraspResult::kLifted)) + " | " +
          std::to_string(count(GraspResult::kClosedOnNothing)) + " | " +
          std::to_string(count(GraspResult::kOutsideFrictionCone)) + " | " +
          std::to_string(count(GraspResult::kSlipped)) + " | " +
          std::to_string(count(GraspResult::kUnreachable)) + " | " +
          (when_correct < 0
               ? std::string("—")
               : Percent(when_correct) + " (" + std::to_string(r.lifted_with_correct_rect) + " / " +
                     std::to_string(r.executed_with_correct_rect) + ")") +
          " |\n";
  }
  // Width-rule ablation.
  header = false;
  for (const auto& r : rows) {
    if (r.kind != ExperimentKind::kWidth) continue;
    if (!header) {
      md += std::string(md.empty() ? "" : "\n") +
            "| setting | width rule | accuracy | decided | EE | executed grasp correct | grasp "
            "success |\n|---|---|---|---|---|---|---|\n";
      header = true;
    }
    md += std::string("| ") + ToString(r.setting) + " | " + r.value + " | " +
          MeanStd(r.accuracy_mean, r.accuracy_std, r.seeds, true) + " | " +
          Percent(r.decided_mean) + " | " + MeanStd(r.ee_mean, r.ee_std, r.seeds, false) + " | " +
          Percent(r.executed_correct_mean) + " | " +
          MeanStd(r.success_mean, r.success_std, r.seeds, true) + " |\n";
  }
  // Adaptation sweep (validation objects, every object met twice): the first visit's own t1 right
  // after adapting, the next objects' t1 before theirs (transfer), the second visit at a new
  // placement before and after its adaptation, the end-of-run network on the first visits' t1
  // (forgetting), forgetting on the source split, how often the top-1 moved and updates were kept.
  header = false;
  for (const auto& r : rows) {
    if (r.kind != ExperimentKind::kAdaptation) continue;
    if (!header) {
      md += std::string(md.empty() ? "" : "\n") +
            "| setting | method | configuration | own t1 after adapting | next objects | second "
            "visit before → after | end of run on first visits | top-1 changed | updates kept | "
            "source split before → after | ms per object |\n"
            "|---|---|---|---|---|---|---|---|---|---|---|\n";
      header = true;
    }
    const std::string source = r.source_after_mean < 0 ? std::string("—")
                                                       : Percent(r.source_before_mean) + " → " +
                                                             Percent(r.source_after_mean);
    md += std::string("| ") + ToString(r.setting) + " | " + Label(r.method) + " | " + r.value +
          " | " + Percent(r.first_visit_accuracy) + " | " + Percent(r.transfer_mean) + " | " +
          Percent(r.second_visit_before) + " → " + Percent(r.second_visit_accuracy) + " | " +
          (r.end_mean < 0 ? std::string("—") : Percent(r.end_mean)) + " | " +
          Percent(r.changed_mean) + " | " + Percent(r.adapted_mean) + " | " + source + " | " +
          Fixed(r.adapt_ms_mean, 0) + " |\n";
  }
  // Strategy ablation, every object met twice: per visit accuracy and EE, and the paper's four
  // objects (accuracy / EE, first visit → second visit), when in the run.
  header = false;
  const std::vector<std::string> named = {"adhesive_tape", "fuji_apple", "comb", "knife"};
  const auto per_object = [](const std::map<std::string, double>& values, const std::string& n,
                             bool percent) {
    const auto it = values.find(n);
    if (it == values.end()) return std::string("—");
    return percent ? Percent(it->second) : Fixed(it->second, 3);
  };
  for (const auto& r : rows) {
    if (r.kind != ExperimentKind::kStrategies) continue;
    if (!header) {
      md.append(md.empty() ? "" : "\n")
          .append(
              "| setting | strategy | accuracy | EE | grasp success | first visit: accuracy / EE "
              "| second visit: accuracy / EE |");
      for (const auto& n : named) md.append(" ").append(n).append(" acc / EE (1st → 2nd) |");
      md += "\n|---|---|---|---|---|---|---|---|---|---|---|\n";
      header = true;
    }
    md += std::string("| ") + ToString(r.setting) + " | " + r.value + " | " +
          MeanStd(r.accuracy_mean, r.accuracy_std, r.seeds, true) + " | " +
          MeanStd(r.ee_mean, r.ee_std, r.seeds, false) + " | " +
          MeanStd(r.success_mean, r.success_std, r.seeds, true) + " | " +
          Percent(r.first_visit_accuracy) + " / " + Fixed(r.first_ee, 3) + " | " +
          Percent(r.second_visit_accuracy) + " / " + Fixed(r.second_ee, 3) + " |";
    for (const auto& n : named) {
      md += " " + per_object(r.object_accuracy, n, true) + " / " +
            per_object(r.object_ee, n, false) + " → " +
            per_object(r.object_accuracy_second, n, true) + " / " +
            per_object(r.object_ee_second, n, false) + " |";
    }
    md += "\n";
  }
  // Epsilon ablation, with the average over settings as in the paper.
  header = false;
  std::map<std::string, std::vector<double>> by_epsilon;
  for (const auto& r : rows) {
    if (r.kind != ExperimentKind::kEpsilon) continue;
    if (!header) {
      md += std::string(md.empty() ? "" : "\n") +
            "| setting | epsilon | accuracy | EE |\n|---|---|---|---|\n";
      header = true;
    }
    by_epsilon[r.value].push_back(r.accuracy_mean);
    md += std::string("| ") + ToString(r.setting) + " | " + r.value + " | " +
          MeanStd(r.accuracy_mean, r.accuracy_std, r.seeds, true) + " | " +
          MeanStd(r.ee_mean, r.ee_std, r.seeds, false) + " |\n";
  }
  for (const auto& [epsilon, values] : by_epsilon) {
    md += "| average | " + epsilon + " | " + Percent(Mean(values)) + " | |\n";
  }
  // Revisit ablation: every object met twice, the second time placed anew; per visit GNet's t1
  // accuracy before -> after the object's adaptation, EE and grasp success; how retrieval did.
  header = false;
  for (const auto& r : rows) {
    if (r.kind != ExperimentKind::kRevisit) continue;
    if (!header) {
      md += std::string(md.empty() ? "" : "\n") +
            "| setting | method | first visit: before → after | EE | success | second visit: "
            "before → after | EE | success | recognised | false match (same category) | OPNet "
            "start = deciding group: second visits (o1's) / same category |\n"
            "|---|---|---|---|---|---|---|---|---|---|---|\n";
      header = true;
    }
    const auto share = [](double v) { return v < 0 ? std::string("—") : Percent(v); };
    md += std::string("| ") + ToString(r.setting) + " | " + Label(r.method) + " | " +
          Percent(r.first_visit_before) + " → " + Percent(r.first_visit_accuracy) + " | " +
          Fixed(r.first_ee, 3) + " | " + Percent(r.first_success) + " | " +
          Percent(r.second_visit_before) + " → " + Percent(r.second_visit_accuracy) + " | " +
          Fixed(r.second_ee, 3) + " | " + Percent(r.second_success) + " | " +
          Percent(r.recognised) + " | " + Percent(r.false_match) + " (" + Percent(r.same_category) +
          ") | " + share(r.opnet_second_hit) + " (" + share(r.first_group_second_hit) + ") / " +
          share(r.opnet_category_hit) + " |\n";
  }
  return md;
}

std::string PerObjectTable(const std::vector<UnitResult>& results) {
  // Per (setting, object): truth rectangles in t1 and each method's top-1 accuracy, means over
  // seeds; where a stage loses an object shows here (no truth, never decided, wrong before and
  // after adapting).
  struct Cell {
    std::vector<double> accuracy, decided;
  };
  std::map<DomainSetting, std::vector<std::string>> object_order;
  std::map<DomainSetting, std::vector<Method>> methods;
  std::map<std::tuple<DomainSetting, std::string, Method>, Cell> cells;
  std::map<std::pair<DomainSetting, std::string>, std::vector<double>> truth;
  for (const auto& r : results) {
    if (r.unit.kind != ExperimentKind::kTable) continue;
    auto& order = object_order[r.unit.setting];
    auto& m = methods[r.unit.setting];
    if (std::find(m.begin(), m.end(), r.unit.method) == m.end()) m.push_back(r.unit.method);
    for (const auto& o : r.objects) {
      if (o.visit != 1) continue;
      if (std::find(order.begin(), order.end(), o.object) == order.end()) order.push_back(o.object);
      Cell& cell = cells[{r.unit.setting, o.object, r.unit.method}];
      cell.accuracy.push_back(o.eval_views > 0 ? static_cast<double>(o.correct) / o.eval_views : 0);
      cell.decided.push_back(o.decided ? 1.0 : 0.0);
      truth[{r.unit.setting, o.object}].push_back(o.truth_rectangles);
    }
  }
  std::string md;
  for (auto& [setting, m] : methods) {
    std::sort(m.begin(), m.end());
    md += std::string(md.empty() ? "" : "\n") + "| " + ToString(setting) +
          " object | truth rects in t1 |";
    std::string rule = "|---|---|";
    for (Method method : m) {
      md.append(" ").append(Label(method)).append(" |");
      rule += "---|";
    }
    for (Method method : m) {
      if (method != Method::kBaseline && method != Method::kFinetuneGt) {
        md.append(" ").append(ToString(method)).append(" decided |");
        rule += "---|";
      }
    }
    md += "\n" + rule + "\n";
    for (const auto& object : object_order[setting]) {
      md += "| " + object + " | " + Fixed(Mean(truth[{setting, object}]), 1) + " |";
      for (Method method : m)
        md.append(" ")
            .append(Percent(Mean(cells[{setting, object, method}].accuracy)))
            .append(" |");
      for (Method method : m) {
        if (method != Method::kBaseline && method != Method::kFinetuneGt)
          md.append(" ")
              .append(Percent(Mean(cells[{setting, object, method}].decided)))
              .append(" |");
      }
      md += "\n";
    }
  }
  return md;
}

}  // namespace eta
