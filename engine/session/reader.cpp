// SessionReader: validated access to a session's manifest, steps, annotations and aux files.
#include <algorithm>
#include <set>

#include "engine/core/error.hpp"
#include "engine/core/files.hpp"
#include "engine/dataset/rectangles.hpp"
#include "engine/session/format.hpp"
#include "engine/session/session.hpp"

namespace eta {

namespace fs = std::filesystem;
using nlohmann::json;
using namespace session_format;

SessionReader SessionReader::Open(const fs::path& dir) {
  SessionScan scan = ScanSession(dir);
  SessionReader reader;
  reader.dir_ = fs::absolute(dir).lexically_normal();
  reader.manifest_ = std::move(scan.manifest);
  reader.steps_ = std::move(scan.steps);
  reader.recovered_ = std::move(scan.recovered);
  reader.ignored_ = std::move(scan.ignored);
  for (auto& entry : reader.steps_) entry.dir = reader.dir_ / kStepsDir / StepName(entry.index);
  return reader;
}

// Open() validated every field, so these cannot throw.
int SessionReader::format_version() const { return manifest_.at("format_version").get<int>(); }
std::string SessionReader::name() const { return manifest_.at("name").get<std::string>(); }
std::string SessionReader::created_at() const {
  return manifest_.at("created_at").get<std::string>();
}
std::string SessionReader::updated_at() const {
  return manifest_.at("updated_at").get<std::string>();
}
std::string SessionReader::tool_version() const {
  return manifest_.at("tool_version").get<std::string>();
}
std::uint64_t SessionReader::seed() const { return manifest_.at("seed").get<std::uint64_t>(); }
const json& SessionReader::settings() const { return manifest_.at("settings"); }
const json& SessionReader::objects() const { return manifest_.at("objects"); }
const json& SessionReader::models() const { return manifest_.at("models"); }

bool SessionReader::HasStep(int index) const {
  const auto it = std::lower_bound(steps_.begin(), steps_.end(), index,
                                   [](const StepEntry& e, int i) { return e.index < i; });
  return it != steps_.end() && it->index == index;
}

StepData SessionReader::LoadStep(int index) const {
  if (!HasStep(index)) {
    std::string range = steps_.empty() ? "it has no steps"
                                       : "its steps are " + std::to_string(steps_.front().index) +
                                             ".." + std::to_string(steps_.back().index);
    Fail(ErrorKind::kNotFound, dir_.string(),
         "step " + std::to_string(index) + " is not in this session (" + range + ")");
  }
  return DecodeStep(dir_ / kStepsDir / StepName(index), index);
}

std::vector<DamagedStep> SessionReader::DamagedSteps() const {
  std::vector<DamagedStep> damaged;
  for (const StepEntry& entry : steps_) {
    const fs::path step_dir = dir_ / kStepsDir / StepName(entry.index);
    try {
      std::error_code ec;
      if (!fs::is_directory(step_dir, ec)) {
        Fail(ErrorKind::kNotFound, step_dir.string(), "step directory does not exist");
      }
      CheckStepFilesExist(step_dir, ReadStepJson(step_dir, entry.index));
    } catch (const Error& e) {
      damaged.push_back({entry.index, e.kind(), e.what()});
    }
  }
  return damaged;
}

std::vector<int> SessionReader::AnnotatedSteps() const {
  std::vector<int> steps;
  for (const auto& [step, files] : ScanAnnotations(dir_)) steps.push_back(step);
  return steps;
}

std::map<std::string, std::vector<GraspRectangle>> SessionReader::LoadAnnotations(int step) const {
  std::map<std::string, std::vector<GraspRectangle>> rectangles;
  const auto annotations = ScanAnnotations(dir_);
  const auto found = annotations.find(step);
  if (found == annotations.end()) return rectangles;
  for (const auto& [annotator, path] : found->second) {
    rectangles[annotator] = ReadCornellRectangles(path);
  }
  return rectangles;
}

std::vector<RectangleVotes> SessionReader::LoadVotes(int step) const {
  auto votes = ReadVotesFile(dir_);
  const auto found = votes.find(step);
  return found == votes.end() ? std::vector<RectangleVotes>{} : found->second;
}

std::vector<GraspRectangle> SessionReader::MergedGroundTruth(int step, int min_votes) const {
  if (min_votes < 0) Fail(ErrorKind::kInvalid, "MergedGroundTruth", "min_votes must be >= 0");
  const auto annotations = LoadAnnotations(step);
  const auto votes = LoadVotes(step);
  std::map<std::pair<std::string, int>, size_t> accepted;
  for (const auto& vote : votes) accepted[{vote.annotator, vote.rectangle}] = vote.accept.size();
  std::vector<GraspRectangle> merged;
  for (const auto& [annotator, rectangles] : annotations) {
    for (size_t i = 0; i < rectangles.size(); ++i) {
      if (!votes.empty()) {
        const auto it = accepted.find({annotator, static_cast<int>(i)});
        const size_t count = it == accepted.end() ? 0 : it->second;
        if (count < static_cast<size_t>(min_votes)) continue;
      }
      merged.push_back(rectangles[i]);
    }
  }
  return merged;
}

std::string SessionReader::ReadAuxFile(const fs::path& relative) const {
  return ReadFile(ResolveAuxPath(dir_, relative));
}

std::vector<fs::path> SessionReader::ListAuxFiles() const {
  std::vector<fs::path> files;
  std::error_code ec;
  for (const char* root : {"knowledge", "models"}) {
    const fs::path base = dir_ / root;
    if (!fs::is_directory(base, ec)) continue;
    for (const auto& item : fs::recursive_directory_iterator(base, ec)) {
      if (!item.is_regular_file(ec) || IsAtomicTemp(item.path().filename().string())) continue;
      files.push_back(item.path().lexically_relative(dir_));
    }
  }
  std::sort(files.begin(), files.end());
  return files;
}

}  // namespace eta
