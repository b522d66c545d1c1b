#pragma once
// The paper's experiments as data (docs/method.md §8). A benchmark run is a list of independent
// units — (kind, setting, method, ablation value, seed) — each running its whole object sequence
// (the method is continual over objects, so a sequence is never split). Every unit's result is a
// file of its own; tables, CSV, JSON and plots are computed from those files alone, so a run
// sharded over processes or cluster nodes merges into exactly the same outputs as a local run.
#include <cstdint>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace eta {

// What a unit measures: the main tables or one of the paper's ablations.
enum class ExperimentKind { kTable, kStrategies, kEpsilon, kRevisit };
// Which network the method starts from (docs/method.md, "Domains").
enum class DomainSetting { kCrossDomain, kSameDomain };
// The paper's rows, in its column order.
enum class Method { kBaseline, kFinetuneGt, kEtaSingle, kEtaMulti };

// "table" | "strategies" | "epsilon" | "revisit"; "cross-domain" | "same-domain"; "baseline" |
// "finetune-gt" | "eta-single" | "eta-multi". The parsers throw Error(kInvalid) naming `what`.
const char* ToString(ExperimentKind kind);
const char* ToString(DomainSetting setting);
const char* ToString(Method method);
ExperimentKind ParseExperimentKind(const std::string& text, const std::string& what);
DomainSetting ParseDomainSetting(const std::string& text, const std::string& what);
Method ParseMethod(const std::string& text, const std::string& what);
// The methods of the main tables, in the paper's column order.
const std::vector<Method>& TableMethods();

struct BenchUnit {
  ExperimentKind kind = ExperimentKind::kTable;
  DomainSetting setting = DomainSetting::kCrossDomain;
  Method method = Method::kBaseline;
  std::string value;  // ablation value ("SE", "4", ...); empty for tables
  uint64_t seed = 0;
  int objects = 27;  // the first N objects of the target sequence

  // A file-name-safe identifier, unique within a run: kind_setting_method[_value]_sN.
  std::string id() const;
};

nlohmann::json ToJson(const BenchUnit& unit);
BenchUnit BenchUnitFromJson(const nlohmann::json& json, const std::string& context);

// One object of one unit's sequence. `visit` counts how often the sequence has shown this object
// (the revisit ablation shows each object twice).
struct ObjectOutcome {
  std::string object;
  std::string category;
  int visit = 1;
  bool rect_correct = false;  // the executed/selected grasp against simulated ground truth
  bool success = false;       // the grasp lifted the object in Bullet
  bool decided = false;       // a view reached S >= epsilon (always true for first-view methods)
  int steps = 0;              // SG: exploration steps until the grasp decision
  double ee = 0.0;            // 1 / SG, 0 when no view decided
  std::string retrieval;      // "new", "matched", or "" when the method has no knowledge module
  double similarity = 0.0;
  int predicted_group = -1;
  double adapt_loss_before = 0.0, adapt_loss_after = 0.0;
  bool adapt_rolled_back = false;
};

nlohmann::json ToJson(const ObjectOutcome& outcome);
ObjectOutcome ObjectOutcomeFromJson(const nlohmann::json& json, const std::string& context);

struct UnitResult {
  BenchUnit unit;
  std::vector<ObjectOutcome> objects;
  double seconds = 0.0;  // wall time; reported, never part of the CSV

  double accuracy() const;  // correct objects / objects (first visits and second visits alike)
  double success() const;
  double mean_ee() const;
  // Accuracy over the objects with `visit` == v (revisit ablation).
  double accuracy_at_visit(int visit) const;
};

nlohmann::json ToJson(const UnitResult& result);
UnitResult UnitResultFromJson(const nlohmann::json& json, const std::string& context);

// <dir>/units/<id>.json, written atomically.
std::filesystem::path UnitResultPath(const std::filesystem::path& dir, const BenchUnit& unit);
void WriteUnitResult(const std::filesystem::path& dir, const UnitResult& result);
// nullopt when the unit has not finished; throws Error(kParse) naming the file when corrupt.
std::optional<UnitResult> ReadUnitResult(const std::filesystem::path& dir, const BenchUnit& unit);
// Every unit file in <dir>/units, sorted by id (the order of CSV rows).
std::vector<UnitResult> ReadAllUnitResults(const std::filesystem::path& dir);

// Aggregate over seeds of one (kind, setting, method, value) row.
struct SummaryRow {
  ExperimentKind kind = ExperimentKind::kTable;
  DomainSetting setting = DomainSetting::kCrossDomain;
  Method method = Method::kBaseline;
  std::string value;
  int seeds = 0;
  int objects = 0;  // per seed
  double accuracy_mean = 0, accuracy_std = 0;
  double success_mean = 0, success_std = 0;
  double ee_mean = 0, ee_std = 0;
  double first_visit_accuracy = 0, second_visit_accuracy = 0;  // revisit only
  // Per object (first visits), means over seeds: the strategy ablation reports the paper's four.
  std::map<std::string, double> object_accuracy, object_ee;
};

// Rows in a fixed order: kind, setting, then method/value in the order first seen in `units`.
std::vector<SummaryRow> Summarise(const std::vector<UnitResult>& results);

// Per-unit CSV (one row per unit, no timings: identical for identical seeds) and the per-object
// CSV (one row per object outcome).
std::string UnitsCsv(const std::vector<UnitResult>& results);
std::string ObjectsCsv(const std::vector<UnitResult>& results);
std::string SummaryCsv(const std::vector<SummaryRow>& rows);

// The paper's numbers for the two main tables (docs/method.md §8), for side-by-side printing.
std::optional<double> PaperAccuracy(DomainSetting setting, Method method);

// Markdown tables shaped like the paper's: main table (accuracy, delta over the baseline, success,
// paper accuracy), strategies (accuracy and EE), epsilon (per setting and average), revisit.
std::string MarkdownTables(const std::vector<SummaryRow>& rows);

// Population standard deviation helper (0 for fewer than two values).
double StdDev(const std::vector<double>& values);

}  // namespace eta
