#pragma once
// What every experiment run shares (`eta bench table`, `eta bench ablation`, `eta bench merge`,
// `eta sweep`): the list of units a run consists of, sharding, running the units that are not
// finished yet, and writing the tables, CSV, JSON and plots from the unit files alone (so a
// sharded run merges byte-identically). How one unit is measured lives in sim/experiment.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "engine/experiment/experiment.hpp"

namespace eta {

// "0", "0-9" or "0,3,5" -> seeds. Throws Error(kInvalid) naming the flag.
std::vector<uint64_t> ParseSeeds(const std::string& text, const std::string& flag);

// The units of a run, in a fixed order (setting, seed, method or ablation value): every process
// that expands the same request gets the same list, so unit I of N is the same everywhere.
struct UnitRequest {
  ExperimentKind kind = ExperimentKind::kTable;
  std::vector<DomainSetting> settings = {DomainSetting::kCrossDomain};
  std::vector<uint64_t> seeds = {0};
  std::vector<Method> methods;      // table: the methods; ablations: the method they run
  std::vector<std::string> values;  // ablations: the values swept; empty for tables
  int objects = 27;
  bool validation = false;  // validation objects (the adaptation sweep) instead of the test ones
};
std::vector<BenchUnit> ExpandUnits(const UnitRequest& request);

// The units of `eta bench ablation --kind K`: strategies (eta-multi x SE,RV,RO,SO,KR; default
// cross-domain), epsilon (eta-multi x 3,4,5; both settings), revisit (eta-single and eta-multi,
// each object twice; both settings), width (eta-multi x ggcnn,opening,gripper; cross-domain),
// adaptation (eta-multi and eta-oracle x DefaultAdaptationSweep() on validation objects;
// cross-domain). `settings` / `values` override the defaults.
const std::vector<std::string>& DefaultAdaptationSweep();
UnitRequest AblationRequest(const std::string& kind, const std::optional<std::string>& settings,
                            const std::vector<uint64_t>& seeds, int objects,
                            const std::optional<std::string>& values);

// "cross-domain", "same-domain", "both" or a comma list; Error(kInvalid) otherwise.
std::vector<DomainSetting> ParseSettingList(const std::string& text);
// A comma list of methods (empty: the main tables' four); Error(kInvalid) naming `flag`.
std::vector<Method> ParseMethodList(const std::string& text, const std::string& flag);

// "I/N" with 0 <= I < N. Throws Error(kInvalid).
struct Shard {
  int index = 0;
  int count = 1;
  bool Owns(size_t unit_index) const {
    return static_cast<int>(unit_index % static_cast<size_t>(count)) == index;
  }
};
Shard ParseShard(const std::string& text);

// Runs every unit this shard owns whose result file is missing (finished units are skipped, so an
// interrupted run resumes), then — unless sharded — writes the outputs. Returns the results of all
// units (read back from DIR) when not sharded, else only those run or found for this shard.
using UnitRunner = std::function<UnitResult(const BenchUnit& unit, int unit_number, int units)>;
std::vector<UnitResult> RunUnits(const std::vector<BenchUnit>& units, const Shard& shard,
                                 const std::filesystem::path& out, const UnitRunner& run);

// units.csv, objects.csv, summary.csv, tables.md, results.json and the PNG plots into `out`.
// Returns the markdown tables.
std::string WriteOutputs(const std::vector<UnitResult>& results, const std::filesystem::path& out);

// The one-line JSON summary `--json` ends with: {"<setting>": {"<method or value>": {accuracy,
// success, ee}}} per kind.
std::string JsonSummaryLine(const std::vector<UnitResult>& results);

}  // namespace eta
