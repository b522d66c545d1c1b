#pragma once
// A session on disk: what the exploration loop did, step by step, so the GUI can replay it, tools
// can read it and a run can be resumed. sessions/README.md documents every file and field.
//
//   <session>/manifest.json                      format, settings, seed, objects, models, step list
//   <session>/steps/0007/                        rgb.png depth.png depth.tiff [mask.png]
//                                                candidates.json step.json
//   <session>/annotations/0007_<annotator>_cpos.txt, votes.json
//   <session>/knowledge/..., <session>/models/...   opaque files written through WriteAuxFile
//
// Crash safety: a step is written into steps/0007.tmp-<pid>/ and the directory is renamed to
// steps/0007 only when every file is complete; the manifest is rewritten (temp + rename) last. A
// complete step directory the manifest does not list (crash between the two renames) is recovered
// on open; temporary directories are ignored by readers and removed by SessionWriter::Resume.
#include <opencv2/core.hpp>

#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "engine/core/error.hpp"
#include "engine/grasp/grasp.hpp"

namespace eta {

// The newest format this build writes and reads. Readers refuse newer versions (kUnsupported).
inline constexpr int kSessionFormatVersion = 1;

// What a session is about; the caller's structures travel as opaque JSON.
struct SessionInfo {
  nlohmann::json settings = nlohmann::json::object();  // the loop settings; must be an object
  std::uint64_t seed = 0;
  nlohmann::json objects = nlohmann::json::array();  // per-object episode summaries; an array
  nlohmann::json models = nlohmann::json::object();  // model ids / checkpoints in use; an object
  std::string name;                                  // optional human label
  std::string tool_version;                          // empty: this build ("eta <version>")
};

// One step of the loop. AppendStep reads the inputs; SessionReader::LoadStep fills every field.
struct StepData {
  cv::Mat rgb;    // CV_8UC3, RGB channel order
  cv::Mat depth;  // CV_32FC1, metres; 0, NaN or inf = no reading (kept exactly in depth.tiff)
  cv::Mat mask;   // CV_8UC1, nonzero = object (stored as 0/255); empty = no mask for this step
  nlohmann::json candidates = nlohmann::json::array();  // every candidate, criteria, terms, score
  nlohmann::json meta = nlohmann::json::object();     // object, viewpoint, pose, intrinsics, stamps
  nlohmann::json summary = nlohmann::json::object();  // small; also copied into the manifest

  // Set by the writer, read back by LoadStep (ignored by AppendStep).
  int index = -1;
  std::string recorded_at;  // ISO 8601 UTC, when AppendStep wrote the step
};

// One entry of a session's step list.
struct StepEntry {
  int index = 0;
  std::filesystem::path dir;  // absolute: <session>/steps/0007
  std::string recorded_at;
  nlohmann::json summary = nlohmann::json::object();
  bool recovered = false;  // found complete on disk but missing from the manifest
};

// Something on disk that is not part of the session (an unfinished write, a stray file).
struct IgnoredEntry {
  std::filesystem::path path;
  std::string reason;
};

// A step the session lists whose files cannot be read (a truncated step.json, a missing image).
struct DamagedStep {
  int index = 0;
  ErrorKind kind = ErrorKind::kParse;
  std::string error;  // the reader's message: the file and what is wrong with it
};

// Votes of the voters on one annotator's rectangle (the paper: 3 annotators, 3 voters).
struct RectangleVotes {
  std::string annotator;
  int rectangle = 0;                // index into that annotator's cpos file for the step
  std::vector<std::string> accept;  // voters who accept the rectangle
  std::vector<std::string> reject;  // voters who reject it
};

nlohmann::json ToJson(const std::vector<RectangleVotes>& votes);
// Throws Error(kParse) naming `where` and the field.
std::vector<RectangleVotes> VotesFromJson(const nlohmann::json& json, std::string_view where);

struct SessionWriterOptions {
  int png_compression = 1;  // zlib level 0..9 for the PNG files (1: fastest that still packs)
  bool durable = true;      // fsync files and directories (survives power loss, not only crashes)
};

// Appends to one session. Holds an exclusive lock on <session>/.writer.lock for its lifetime (a
// second writer on the same session fails with kResource; the lock dies with the process). Not
// thread-safe: use it from one thread.
class SessionWriter {
 public:
  // Creates a session in `dir` (created if absent). Refuses (kInvalid) a directory that already
  // holds a session (use Resume) or that is not empty.
  static SessionWriter Create(const std::filesystem::path& dir, const SessionInfo& info,
                              const SessionWriterOptions& options = {});
  // Reopens an existing session to append: validates it like SessionReader::Open, adds recovered
  // steps to the manifest, removes unfinished temporary writes; the next step index continues
  // after the highest one on disk.
  static SessionWriter Resume(const std::filesystem::path& dir,
                              const SessionWriterOptions& options = {});

  SessionWriter(SessionWriter&&) noexcept;
  SessionWriter& operator=(SessionWriter&&) noexcept;
  ~SessionWriter();

  // Writes every file of the step, commits it by renaming its directory, then rewrites the
  // manifest. Returns the step index. Bad input -> Error(kInvalid) naming the field.
  int AppendStep(const StepData& step);

  void SetSettings(const nlohmann::json& settings);  // an object
  void SetObjects(const nlohmann::json& objects);    // an array
  void SetModels(const nlohmann::json& models);      // an object
  // Writes an opaque file below knowledge/ or models/ atomically, e.g. "models/gnet_obj03.pt".
  void WriteAuxFile(const std::filesystem::path& relative, std::string_view bytes);

  // Writes annotations/<step>_<annotator>_cpos.txt atomically (replacing that annotator's
  // rectangles for the step). Annotator names: letters, digits, '.', '-', '_' (not leading '.').
  // Replacing different rectangles drops the votes on that annotator's old rectangles.
  void AddAnnotation(int step, const std::string& annotator,
                     const std::vector<GraspRectangle>& rectangles);
  // Replaces the votes recorded for `step` (an empty list removes them). Every vote must name an
  // existing annotation and rectangle of the step (kInvalid otherwise).
  void SetVotes(int step, const std::vector<RectangleVotes>& votes);

  const std::filesystem::path& dir() const;
  int next_step() const;
  const std::vector<StepEntry>& steps() const;
  const std::vector<int>& recovered() const;         // by Resume
  const std::vector<IgnoredEntry>& ignored() const;  // by Resume (removed or left in place)

 private:
  struct State;
  explicit SessionWriter(std::unique_ptr<State> state);
  std::unique_ptr<State> state_;
};

// Reads a session (no lock: a live session can be read while its writer appends; reopen to see
// new steps).
class SessionReader {
 public:
  // Missing manifest -> kNotFound; not JSON or a missing/mistyped field -> kParse naming the
  // field; a newer format -> kUnsupported.
  static SessionReader Open(const std::filesystem::path& dir);

  const std::filesystem::path& dir() const { return dir_; }
  const nlohmann::json& manifest() const { return manifest_; }
  int format_version() const;
  std::string name() const;
  std::string created_at() const;
  std::string updated_at() const;
  std::string tool_version() const;
  std::uint64_t seed() const;
  const nlohmann::json& settings() const;
  const nlohmann::json& objects() const;
  const nlohmann::json& models() const;

  // Ascending by index: the manifest's steps plus the recovered ones.
  const std::vector<StepEntry>& steps() const { return steps_; }
  const std::vector<int>& recovered() const { return recovered_; }
  const std::vector<IgnoredEntry>& ignored() const { return ignored_; }
  bool HasStep(int index) const;

  // Decodes every file of the step and checks it against step.json. A missing file ->
  // kNotFound, a corrupt one -> kParse, both naming the file.
  StepData LoadStep(int index) const;

  // Steps whose step.json cannot be read or validated, or that lack a file it lists, ascending.
  // Reads only the step.json files (cheap); LoadStep also decodes the images.
  std::vector<DamagedStep> DamagedSteps() const;

  // Steps with at least one annotation file, ascending.
  std::vector<int> AnnotatedSteps() const;
  // Annotator -> rectangles (NaN rectangles skipped, as Cornell's loaders do).
  std::map<std::string, std::vector<GraspRectangle>> LoadAnnotations(int step) const;
  std::vector<RectangleVotes> LoadVotes(int step) const;
  // Ground truth for a step: every annotator's rectangles (annotators by name, then file order)
  // that at least `min_votes` voters accept; all of them when the step has no votes at all.
  std::vector<GraspRectangle> MergedGroundTruth(int step, int min_votes = 2) const;

  // An opaque file below knowledge/ or models/; kNotFound when absent.
  std::string ReadAuxFile(const std::filesystem::path& relative) const;
  // Every file below knowledge/ and models/, relative to the session, sorted.
  std::vector<std::filesystem::path> ListAuxFiles() const;

 private:
  SessionReader() = default;
  std::filesystem::path dir_;
  nlohmann::json manifest_;
  std::vector<StepEntry> steps_;
  std::vector<int> recovered_;
  std::vector<IgnoredEntry> ignored_;
};

}  // namespace eta
