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

#include "engine/grasp/execution.hpp"

namespace eta {

// What a unit measures: the main tables or one of the paper's ablations.
enum class ExperimentKind { kTable, kStrategies, kEpsilon, kRevisit, kWidth, kAdaptation };
// Which network the method starts from (docs/method.md, "Domains").
enum class DomainSetting { kCrossDomain, kSameDomain };
// The paper's rows, in its column order, then the oracle diagnostic (docs/method.md §7: ETA with
// each used view's ground truth as its labels; it bounds the adaptation, it is not a method).
enum class Method { kBaseline, kFinetuneGt, kEtaSingle, kEtaMulti, kEtaOracle };

// "table" | "strategies" | "epsilon" | "revisit" | "width" | "adaptation"; "cross-domain" |
// "same-domain"; "baseline" | "finetune-gt" | "eta-single" | "eta-multi" | "eta-oracle". The
// parsers throw Error(kInvalid) naming `what`. Label() adds "(diagnostic)" to the oracle.
const char* ToString(ExperimentKind kind);
const char* ToString(DomainSetting setting);
const char* ToString(Method method);
ExperimentKind ParseExperimentKind(const std::string& text, const std::string& what);
DomainSetting ParseDomainSetting(const std::string& text, const std::string& what);
Method ParseMethod(const std::string& text, const std::string& what);
// The methods of the main tables, in the paper's column order.
const std::vector<Method>& TableMethods();
std::string Label(Method method);

struct BenchUnit {
  ExperimentKind kind = ExperimentKind::kTable;
  DomainSetting setting = DomainSetting::kCrossDomain;
  Method method = Method::kBaseline;
  std::string value;  // ablation value ("SE", "4", ...); empty for tables
  uint64_t seed = 0;
  int objects = 27;         // the first N objects of the target sequence
  bool validation = false;  // the validation objects (validation set, target environment) instead

  // A file-name-safe identifier, unique within a run: kind_setting_method[_value]_sN.
  std::string id() const;
};

nlohmann::json ToJson(const BenchUnit& unit);
BenchUnit BenchUnitFromJson(const nlohmann::json& json, const std::string& context);

// One object of one unit's sequence. `visit` counts how often the sequence has shown this object
// (the revisit ablation shows each object twice). Accuracy (docs/method.md §8) is the method's own
// network's top-1 on the object's evaluation views; the robot-level figures sit beside it.
struct ObjectOutcome {
  std::string object;
  std::string category;
  int visit = 1;
  int eval_views = 0;         // evaluation views scored (1 for t1)
  int correct = 0;            // ... whose top-1 matched the truth (ETA: right after its adaptation)
  int correct_before = 0;     // ETA: the same network before this object's adaptation
  bool top1_changed = false;  // ETA: the adaptation moved some evaluation view's top-1
  int truth_rectangles = 0;   // ground-truth rectangles in the first evaluation view
  bool rect_correct = false;  // the executed grasp against the truth of its view (undecided: no)
  bool success = false;       // the grasp lifted the object in Bullet
  GraspResult grasp_result = GraspResult::kNotExecuted;  // how the executed grasp ended
  bool decided = false;   // a view reached S >= epsilon (always true for first-view methods)
  int steps = 0;          // SG: exploration steps until the grasp decision
  double ee = 0.0;        // 1 / SG, 0 when no view decided
  std::string retrieval;  // "new", "matched", or "" when the method has no knowledge module
  double similarity = 0.0;
  std::string retrieved_object, retrieved_category;  // the top pool entry's (empty: none)
  int predicted_group = -1;  // OPNet's start group when matched (-1: no match)
  int grasp_group = -1;      // the observation group whose view decided (-1: undecided)
  bool adapted = false;      // an update was made and kept
  double adapt_loss_before = 0.0, adapt_loss_after = 0.0;
  bool adapt_rolled_back = false;
  int pseudo_labels = 0, pseudo_labels_correct = 0;
  double adapt_ms = 0.0;      // reported in the adaptation sweep only, never in the CSV
  std::string start_network;  // ETA: the network the object started from (NetworkStart)
  // ETA: the network the next object would start from at the end of the run, on this object's
  // t1 view (forgetting; the adaptation sweep); -1 when not measured.
  int correct_end = -1;
};

nlohmann::json ToJson(const ObjectOutcome& outcome);
ObjectOutcome ObjectOutcomeFromJson(const nlohmann::json& json, const std::string& context);

struct UnitResult {
  BenchUnit unit;
  std::vector<ObjectOutcome> objects;
  // Top-1 accuracy on held-out source-domain views before / after the whole sequence (forgetting;
  // the adaptation sweep), < 0 when not measured.
  double source_accuracy_before = -1.0, source_accuracy_after = -1.0;
  double seconds = 0.0;  // wall time; reported, never part of the CSV

  double accuracy() const;  // correct evaluation views / views (all visits alike)
  double accuracy_before() const;
  // The accuracy before adapting on the objects after the first: what the earlier adaptations
  // left for the next objects (transfer).
  double transfer() const;
  double success() const;
  double mean_ee() const;
  double decided() const;
  double executed_correct() const;        // executed grasp rectangles correct / objects
  double changed() const;                 // objects whose top-1 changed / objects
  double adapted() const;                 // objects with a kept update / objects
  double pseudo_label_precision() const;  // correct pseudo-labels / pseudo-labels (0 when none)
  double mean_adapt_ms() const;
  // Accuracy over the objects with `visit` == v (revisit ablation).
  double accuracy_at_visit(int visit) const;
  double accuracy_before_at_visit(int visit) const;
  // First visits only: the end-of-run network on their t1 views (-1 when not measured).
  double end_accuracy() const;
  // Per visit: mean EE and grasp success; retrieval (docs/method.md §3, "Recognition"): second
  // visits whose top entry is the same object at or above the threshold, first visits matched to
  // another object, and to another object of the same category (shares of the visits).
  double ee_at_visit(int visit) const;
  double success_at_visit(int visit) const;
  double recognised() const;
  double false_match() const;
  double same_category_match() const;
  // OPNet (docs/method.md §3): among decided second visits that recognised their object, and among
  // decided first visits matched to another object of the same category, the share whose start
  // group is the group that decided; -1 when there is no such visit. The same share for group o1
  // (where a new object starts) is the reference.
  double opnet_second_hit() const;
  double opnet_category_hit() const;
  double first_group_second_hit() const;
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
  double decided_mean = 0, executed_correct_mean = 0;
  double before_mean = 0, transfer_mean = 0, changed_mean = 0, adapted_mean = 0;
  double precision_mean = 0, adapt_ms_mean = 0;
  double source_before_mean = -1, source_after_mean = -1;
  double first_visit_accuracy = 0, second_visit_accuracy = 0;  // revisit only
  double second_visit_before = 0;  // the second visit's start network, before its adaptation
  double first_visit_before = 0;
  double first_ee = 0, second_ee = 0, first_success = 0, second_success = 0;
  double recognised = 0, false_match = 0, same_category = 0;
  double opnet_second_hit = -1, opnet_category_hit = -1, first_group_second_hit = -1;
  double end_mean = -1;  // end-of-run network on the first visits' t1 views
  // Executed grasps over every seed, by how they ended (docs/method.md §1, "Why grasps fail"), and
  // the share of those with a correct rectangle that lifted the object (-1: none had one).
  std::map<GraspResult, int> grasp_results;
  int executed_with_correct_rect = 0, lifted_with_correct_rect = 0;
  double success_when_correct() const {
    return executed_with_correct_rect > 0
               ? static_cast<double>(lifted_with_correct_rect) / executed_with_correct_rect
               : -1.0;
  }
  // Per object (first visits), means over seeds: the strategy ablation reports the paper's four.
  std::map<std::string, double> object_accuracy, object_ee;
  std::map<std::string, double> object_accuracy_second, object_ee_second;  // second visits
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

// Per setting and object (first visits): the truth rectangles of its t1 view and each method's
// top-1 accuracy, means over seeds; empty when the results hold no main-table unit.
std::string PerObjectTable(const std::vector<UnitResult>& results);

// Population standard deviation helper (0 for fewer than two values).
double StdDev(const std::vector<double>& values);

}  // namespace eta
