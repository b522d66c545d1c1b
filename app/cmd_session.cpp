// `eta session info` and `eta session export-cornell`: read a recorded session
// (sessions/README.md).
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "app/commands.hpp"
#include "engine/core/error.hpp"
#include "engine/session/cornell_export.hpp"
#include "engine/session/session.hpp"

namespace eta::app {
namespace {

using nlohmann::json;

std::string OneSession(Args& args) {
  const std::vector<std::string> words = args.Positionals();
  args.Finish();
  if (words.size() != 1) {
    Fail(ErrorKind::kInvalid, "SESSION",
         "expected exactly one SESSION directory, got " + std::to_string(words.size()));
  }
  return words[0];
}

// A readable label for one entry of the caller-defined objects list.
std::string ObjectLabel(const json& object, size_t index) {
  if (object.is_string()) return object.get<std::string>();
  if (object.is_object()) {
    for (const char* key : {"name", "object", "id"}) {
      const auto it = object.find(key);
      if (it != object.end() && it->is_string()) return it->get<std::string>();
    }
  }
  return std::string("#").append(std::to_string(index));
}

json Summarise(const SessionReader& session, int min_votes, bool verify) {
  json summary = {{"session", session.dir().string()},
                  {"name", session.name()},
                  {"format_version", session.format_version()},
                  {"supported_format_version", kSessionFormatVersion},
                  {"created_at", session.created_at()},
                  {"updated_at", session.updated_at()},
                  {"tool_version", session.tool_version()},
                  {"seed", session.seed()},
                  {"steps", session.steps().size()},
                  {"recovered", session.recovered()},
                  {"models", session.models()}};
  if (!session.steps().empty()) {
    summary["first_step"] = session.steps().front().index;
    summary["last_step"] = session.steps().back().index;
  }
  json ignored = json::array();
  for (const auto& entry : session.ignored()) {
    ignored.push_back({{"path", entry.path.string()}, {"reason", entry.reason}});
  }
  summary["ignored"] = ignored;
  json damaged = json::array();
  for (const DamagedStep& step : session.DamagedSteps()) {
    damaged.push_back(
        {{"step", step.index}, {"kind", std::string(ToString(step.kind))}, {"error", step.error}});
  }
  summary["damaged"] = damaged;
  json objects = json::array();
  for (size_t i = 0; i < session.objects().size(); ++i) {
    objects.push_back(ObjectLabel(session.objects()[i], i));
  }
  summary["objects"] = objects;

  std::map<std::string, std::pair<int, int>> per_annotator;  // steps, rectangles
  int rectangles = 0, merged = 0, voted_steps = 0;
  const std::vector<int> annotated = session.AnnotatedSteps();
  for (int step : annotated) {
    for (const auto& [annotator, list] : session.LoadAnnotations(step)) {
      per_annotator[annotator].first += 1;
      per_annotator[annotator].second += static_cast<int>(list.size());
      rectangles += static_cast<int>(list.size());
    }
    if (!session.LoadVotes(step).empty()) ++voted_steps;
    merged += static_cast<int>(session.MergedGroundTruth(step, min_votes).size());
  }
  json annotators = json::object();
  for (const auto& [name, counts] : per_annotator) {
    annotators[name] = {{"steps", counts.first}, {"rectangles", counts.second}};
  }
  summary["annotations"] = {{"steps", annotated.size()}, {"rectangles", rectangles},
                            {"annotators", annotators},  {"voted_steps", voted_steps},
                            {"min_votes", min_votes},    {"merged_rectangles", merged}};
  json aux = json::array();
  for (const auto& path : session.ListAuxFiles()) aux.push_back(path.string());
  summary["aux_files"] = aux;

  if (verify) {
    json problems = json::array();
    int ok = 0;
    for (const auto& entry : session.steps()) {
      try {
        session.LoadStep(entry.index);
        ++ok;
      } catch (const Error& e) {
        problems.push_back({{"step", entry.index}, {"error", e.what()}});
      }
    }
    summary["verified"] = {{"ok", ok}, {"problems", problems}};
  }
  return summary;
}

void PrintSummary(const json& s) {
  const std::string name = s["name"].get<std::string>();
  std::printf("session      %s%s\n", s["session"].get<std::string>().c_str(),
              name.empty() ? "" : (" (" + name + ")").c_str());
  std::printf("format       %d (this build reads up to %d)\n", s["format_version"].get<int>(),
              s["supported_format_version"].get<int>());
  std::printf(
      "written by   %s, created %s, updated %s\n", s["tool_version"].get<std::string>().c_str(),
      s["created_at"].get<std::string>().c_str(), s["updated_at"].get<std::string>().c_str());
  std::printf("seed         %llu\n",
              static_cast<unsigned long long>(s["seed"].get<std::uint64_t>()));
  if (s.contains("first_step")) {
    std::printf("steps        %zu (%d..%d)\n", s["steps"].get<size_t>(), s["first_step"].get<int>(),
                s["last_step"].get<int>());
  } else {
    std::printf("steps        0\n");
  }
  if (!s["recovered"].empty()) {
    std::printf("recovered    %s (complete on disk, missing from the manifest)\n",
                s["recovered"].dump().c_str());
  }
  for (const auto& entry : s["ignored"]) {
    std::printf("ignored      %s: %s\n", entry["path"].get<std::string>().c_str(),
                entry["reason"].get<std::string>().c_str());
  }
  if (!s["damaged"].empty()) {
    const size_t count = s["damaged"].size();
    std::printf("damaged      %zu %s cannot be read (export-cornell skips %s)\n", count,
                count == 1 ? "step" : "steps", count == 1 ? "it" : "them");
    for (const auto& step : s["damaged"]) {
      std::printf("  step %d: %s\n", step["step"].get<int>(),
                  step["error"].get<std::string>().c_str());
    }
  }
  std::string objects;
  for (const auto& name : s["objects"]) {
    objects += (objects.empty() ? "" : ", ") + name.get<std::string>();
  }
  std::printf("objects      %zu%s%s\n", s["objects"].size(), objects.empty() ? "" : ": ",
              objects.c_str());
  std::printf("models       %s\n", s["models"].dump().c_str());
  const json& a = s["annotations"];
  std::printf(
      "annotations  %zu steps, %d rectangles, votes on %d steps; merged ground truth "
      "(>= %d votes, or all where nobody voted): %d rectangles\n",
      a["steps"].get<size_t>(), a["rectangles"].get<int>(), a["voted_steps"].get<int>(),
      a["min_votes"].get<int>(), a["merged_rectangles"].get<int>());
  for (const auto& [name, counts] : a["annotators"].items()) {
    std::printf("  %-10s %d steps, %d rectangles\n", name.c_str(), counts["steps"].get<int>(),
                counts["rectangles"].get<int>());
  }
  if (!s["aux_files"].empty()) {
    std::printf("aux files    %zu\n", s["aux_files"].size());
    for (const auto& path : s["aux_files"]) {
      std::printf("  %s\n", path.get<std::string>().c_str());
    }
  }
  if (s.contains("verified")) {
    const json& v = s["verified"];
    std::printf("verified     %d steps decode%s\n", v["ok"].get<int>(),
                v["problems"].empty() ? ", no problems" : "");
    for (const auto& problem : v["problems"]) {
      std::printf("  step %d: %s\n", problem["step"].get<int>(),
                  problem["error"].get<std::string>().c_str());
    }
  }
}

}  // namespace

int RunSessionInfo(Args& args) {
  const bool as_json = args.Flag("--json");
  const bool verify = args.Flag("--verify");
  const int min_votes = args.Int("--min-votes", 2);
  const std::string dir = OneSession(args);
  if (min_votes < 0) Fail(ErrorKind::kInvalid, "--min-votes", "must be >= 0");
  const SessionReader session = SessionReader::Open(dir);
  const json summary = Summarise(session, min_votes, verify);
  if (as_json) {
    std::printf("%s\n", summary.dump(2).c_str());
  } else {
    PrintSummary(summary);
  }
  return verify && !summary["verified"]["problems"].empty() ? 1 : 0;
}

int RunSessionExportCornell(Args& args) {
  CornellExportOptions options;
  const std::string out = args.Require("--out");
  options.min_votes = args.Int("--min-votes", 2);
  options.annotated_only = args.Flag("--annotated-only");
  options.overwrite = args.Flag("--overwrite");
  const std::string dir = OneSession(args);
  const SessionReader session = SessionReader::Open(dir);
  const CornellExportReport report = ExportCornell(session, out, options);
  for (const DamagedStep& step : report.damaged) {
    std::fprintf(stderr, "warning: skipped damaged step %d: %s\n", step.index, step.error.c_str());
  }
  std::printf(
      "exported %zu samples with %d ground-truth rectangles (>= %d votes, or all where nobody "
      "voted) to %s\n",
      report.samples.size(), report.rectangles, options.min_votes, out.c_str());
  if (report.without_rectangles > 0) {
    std::printf("  %d samples have no rectangles (empty pcdNNNNcpos.txt)%s\n",
                report.without_rectangles,
                options.annotated_only ? "" : "; --annotated-only leaves unannotated steps out");
  }
  if (report.skipped_unannotated > 0) {
    std::printf("  %d unannotated steps skipped\n", report.skipped_unannotated);
  }
  if (!report.damaged.empty()) {
    std::printf("  %zu damaged %s skipped (listed in eta_export.json)\n", report.damaged.size(),
                report.damaged.size() == 1 ? "step" : "steps");
  }
  return 0;
}

}  // namespace eta::app
