#pragma once
// Internal to engine/session: names, manifest and step.json validation, image encoding and the
// directory scan shared by SessionWriter and SessionReader. Not a public API; sessions/README.md
// is the format's contract.
#include <opencv2/core.hpp>

#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "engine/session/session.hpp"

namespace eta::session_format {

namespace fs = std::filesystem;
using nlohmann::json;

inline constexpr const char* kFormatName = "eta-session";
inline constexpr const char* kManifestFile = "manifest.json";
inline constexpr const char* kStepFile = "step.json";
inline constexpr const char* kLockFile = ".writer.lock";
inline constexpr const char* kStepsDir = "steps";
inline constexpr const char* kAnnotationsDir = "annotations";
inline constexpr const char* kVotesFile = "votes.json";
inline constexpr const char* kCposSuffix = "_cpos.txt";

// "0007" (at least four digits).
std::string StepName(int index);
// The index of a step directory name ("0007" -> 7); empty for anything else.
std::optional<int> ParseStepName(std::string_view name);
// "0007.tmp-1234" -> 7: an unfinished step write.
std::optional<int> ParseStepTempName(std::string_view name);
// "manifest.json.tmp.1234": a WriteFileAtomic temporary.
bool IsAtomicTemp(std::string_view name);

std::string NowIso8601();
std::string BuildToolVersion();

// Serialises JSON; invalid UTF-8 -> Error(kInvalid) naming `what`.
std::string Dump(const json& value, std::string_view what);
// Parses a whole file as JSON; missing -> kNotFound, malformed -> kParse, naming the file.
json ReadJsonFile(const fs::path& path);

// Validates a manifest (format, then version, then every field); throws naming `where` and the
// field. Returns its step entries (dir made absolute under `session`).
std::vector<StepEntry> ValidateManifest(const json& manifest, const fs::path& session,
                                        const std::string& where);
json StepEntryToJson(const StepEntry& entry);

// The files of a step, encoded; step.json last.
struct EncodedStep {
  std::vector<std::pair<std::string, std::string>> files;  // name -> bytes
};
EncodedStep EncodeStep(const StepData& step, int index, const std::string& recorded_at,
                       int png_compression);
// Reads and checks steps/NNNN/step.json; returns it. Throws naming the file.
json ReadStepJson(const fs::path& step_dir, int index);
// Throws kNotFound naming the first file step.json lists that is not on disk.
void CheckStepFilesExist(const fs::path& step_dir, const json& step_json);
StepData DecodeStep(const fs::path& step_dir, int index);

// What is on disk.
struct SessionScan {
  json manifest;
  std::vector<StepEntry> steps;  // ascending, manifest + recovered
  std::vector<int> recovered;
  std::vector<IgnoredEntry> ignored;
  std::vector<fs::path> stale_temporaries;  // unfinished writes a writer may delete
  int next_index = 0;  // after every numbered step directory on disk or in the manifest
};
SessionScan ScanSession(const fs::path& session);

// Annotations.
void ValidateAnnotator(const std::string& annotator, std::string_view where);
fs::path AnnotationPath(const fs::path& session, int step, const std::string& annotator);
// step -> annotator -> cpos file.
std::map<int, std::map<std::string, fs::path>> ScanAnnotations(const fs::path& session);
// step -> votes; an absent votes.json is no votes.
std::map<int, std::vector<RectangleVotes>> ReadVotesFile(const fs::path& session);
std::string FormatVotesFile(const std::map<int, std::vector<RectangleVotes>>& votes);

// knowledge/... or models/... -> absolute path; anything else -> kInvalid.
fs::path ResolveAuxPath(const fs::path& session, const fs::path& relative);

}  // namespace eta::session_format
