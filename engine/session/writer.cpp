// SessionWriter: create / resume a session, append steps crash-safely, annotations and aux files.
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <set>

#include "engine/core/error.hpp"
#include "engine/core/files.hpp"
#include "engine/dataset/rectangles.hpp"
#include "engine/session/format.hpp"
#include "engine/session/session.hpp"

namespace eta {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using namespace session_format;

std::string Errno() { return std::strerror(errno); }

void SyncPath(const fs::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) Fail(ErrorKind::kIo, path.string(), "cannot open to fsync: " + Errno());
  const int result = ::fsync(fd);
  const std::string reason = result != 0 ? Errno() : "";
  ::close(fd);
  if (result != 0) Fail(ErrorKind::kIo, path.string(), "fsync failed: " + reason);
}

// Writes a new file (in a directory nobody else reads yet).
void WriteNewFile(const fs::path& path, std::string_view bytes, bool durable) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) Fail(ErrorKind::kIo, path.string(), "cannot create: " + Errno());
  size_t written = 0;
  while (written < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + written, bytes.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      const std::string reason = Errno();
      ::close(fd);
      Fail(ErrorKind::kIo, path.string(), "write failed: " + reason);
    }
    written += static_cast<size_t>(n);
  }
  if (durable && ::fsync(fd) != 0) {
    const std::string reason = Errno();
    ::close(fd);
    Fail(ErrorKind::kIo, path.string(), "fsync failed: " + reason);
  }
  if (::close(fd) != 0) Fail(ErrorKind::kIo, path.string(), "close failed: " + Errno());
}

// Temp + rename, under the name WriteFileAtomic uses (<file>.tmp.<pid>) so scans recognise it.
void WriteAtomic(const fs::path& path, std::string_view bytes, bool durable) {
  if (durable) {
    WriteFileAtomic(path, bytes);
    return;
  }
  std::error_code ec;
  fs::create_directories(path.parent_path(), ec);
  if (ec)
    Fail(ErrorKind::kIo, path.parent_path().string(), "cannot create directory: " + ec.message());
  const fs::path temp = path.string() + ".tmp." + std::to_string(::getpid());
  fs::remove(temp, ec);
  WriteNewFile(temp, bytes, false);
  fs::rename(temp, path, ec);
  if (ec) {
    fs::remove(temp, ec);
    Fail(ErrorKind::kIo, path.string(), "cannot rename temporary file into place: " + ec.message());
  }
}

bool DirectoryIsEmptyForCreate(const fs::path& dir) {
  std::error_code ec;
  for (const auto& item : fs::directory_iterator(dir, ec)) {
    // A lock left by a Create that died before its manifest was written.
    if (item.path().filename() != kLockFile) return false;
  }
  return !ec;
}

void CheckVoterName(const std::string& voter, const std::string& where) {
  ValidateAnnotator(voter, where);  // same alphabet for annotators and voters
}

bool SameRectangles(const std::vector<GraspRectangle>& a, const std::vector<GraspRectangle>& b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    for (size_t k = 0; k < 4; ++k) {
      if (a[i].corners[k] != b[i].corners[k]) return false;
    }
  }
  return true;
}

}  // namespace

struct SessionWriter::State {
  fs::path dir;
  SessionWriterOptions options;
  json manifest;
  std::vector<StepEntry> steps;
  std::vector<int> recovered;
  std::vector<IgnoredEntry> ignored;
  int next_index = 0;
  int lock_fd = -1;

  State() = default;
  State(const State&) = delete;
  State& operator=(const State&) = delete;
  ~State() {
    if (lock_fd >= 0) ::close(lock_fd);  // releases the flock
  }

  // One writer per session: an flock the kernel drops when the process dies, so a crashed writer
  // never blocks a resume.
  void Lock() {
    const fs::path path = dir / kLockFile;
    lock_fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (lock_fd < 0) Fail(ErrorKind::kIo, path.string(), "cannot open the writer lock: " + Errno());
    if (::flock(lock_fd, LOCK_EX | LOCK_NB) != 0) {
      const bool busy = errno == EWOULDBLOCK;
      const std::string reason = Errno();
      char holder[32] = {};
      const ssize_t n = ::pread(lock_fd, holder, sizeof(holder) - 1, 0);
      ::close(lock_fd);
      lock_fd = -1;
      if (busy) {
        Fail(ErrorKind::kResource, dir.string(),
             "session is open for writing by another SessionWriter" +
                 (n > 0 ? " (process " + std::string(holder, static_cast<size_t>(n)) + ")"
                        : std::string()));
      }
      Fail(ErrorKind::kIo, path.string(), "cannot lock: " + reason);
    }
    const std::string pid = std::to_string(::getpid());
    if (::ftruncate(lock_fd, 0) == 0) {
      [[maybe_unused]] const ssize_t n = ::pwrite(lock_fd, pid.data(), pid.size(), 0);
    }
  }

  void WriteManifest() {
    manifest["updated_at"] = NowIso8601();
    json list = json::array();
    for (const auto& entry : steps) list.push_back(StepEntryToJson(entry));
    manifest["steps"] = std::move(list);
    WriteAtomic(dir / kManifestFile, Dump(manifest, "manifest"), options.durable);
  }

  const StepEntry* FindStep(int index) const {
    const auto it = std::lower_bound(steps.begin(), steps.end(), index,
                                     [](const StepEntry& e, int i) { return e.index < i; });
    return it != steps.end() && it->index == index ? &*it : nullptr;
  }

  void RequireStep(int index, const char* what) const {
    if (FindStep(index) == nullptr) {
      Fail(ErrorKind::kNotFound, dir.string(),
           std::string(what) + ": step " + std::to_string(index) + " is not in this session");
    }
  }
};

SessionWriter::SessionWriter(std::unique_ptr<State> state) : state_(std::move(state)) {}
SessionWriter::SessionWriter(SessionWriter&&) noexcept = default;
SessionWriter& SessionWriter::operator=(SessionWriter&&) noexcept = default;
SessionWriter::~SessionWriter() = default;

SessionWriter SessionWriter::Create(const fs::path& dir, const SessionInfo& info,
                                    const SessionWriterOptions& options) {
  std::error_code ec;
  if (fs::exists(dir, ec)) {
    if (!fs::is_directory(dir, ec)) {
      Fail(ErrorKind::kInvalid, dir.string(), "exists and is not a directory");
    }
    if (fs::exists(dir / kManifestFile, ec)) {
      Fail(ErrorKind::kInvalid, dir.string(),
           "already holds a session (manifest.json); use SessionWriter::Resume to append");
    }
    if (!DirectoryIsEmptyForCreate(dir)) {
      Fail(ErrorKind::kInvalid, dir.string(),
           "directory is not empty and holds no session; refusing to write a session into it");
    }
  }
  if (!info.settings.is_object()) {
    Fail(ErrorKind::kInvalid, "SessionInfo.settings", "must be a JSON object");
  }
  if (!info.objects.is_array())
    Fail(ErrorKind::kInvalid, "SessionInfo.objects", "must be a JSON array");
  if (!info.models.is_object())
    Fail(ErrorKind::kInvalid, "SessionInfo.models", "must be a JSON object");
  if (options.png_compression < 0 || options.png_compression > 9) {
    Fail(ErrorKind::kInvalid, "SessionWriterOptions.png_compression", "must be in 0..9");
  }
  fs::create_directories(dir, ec);
  if (ec)
    Fail(ErrorKind::kIo, dir.string(), "cannot create the session directory: " + ec.message());

  auto state = std::make_unique<State>();
  state->dir = fs::absolute(dir).lexically_normal();
  state->options = options;
  state->Lock();
  if (fs::exists(state->dir / kManifestFile, ec)) {  // another Create won the race
    Fail(ErrorKind::kInvalid, dir.string(), "already holds a session (created concurrently)");
  }
  const std::string now = NowIso8601();
  state->manifest = {
      {"format", kFormatName},
      {"format_version", kSessionFormatVersion},
      {"name", info.name},
      {"created_at", now},
      {"updated_at", now},
      {"tool_version", info.tool_version.empty() ? BuildToolVersion() : info.tool_version},
      {"seed", info.seed},
      {"settings", info.settings},
      {"objects", info.objects},
      {"models", info.models},
      {"steps", json::array()},
  };
  state->WriteManifest();  // first: a directory without it is not a session yet
  for (const char* sub : {kStepsDir, kAnnotationsDir, "knowledge", "models"}) {
    fs::create_directories(state->dir / sub, ec);
    if (ec) Fail(ErrorKind::kIo, (state->dir / sub).string(), "cannot create: " + ec.message());
  }
  if (options.durable) SyncPath(state->dir);
  return SessionWriter(std::move(state));
}

SessionWriter SessionWriter::Resume(const fs::path& dir, const SessionWriterOptions& options) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    Fail(ErrorKind::kNotFound, dir.string(), "session directory does not exist");
  }
  if (!fs::exists(dir / kManifestFile, ec)) {
    Fail(ErrorKind::kNotFound, (dir / kManifestFile).string(),
         "no session manifest (not a session directory)");
  }
  if (options.png_compression < 0 || options.png_compression > 9) {
    Fail(ErrorKind::kInvalid, "SessionWriterOptions.png_compression", "must be in 0..9");
  }
  auto state = std::make_unique<State>();
  state->dir = fs::absolute(dir).lexically_normal();
  state->options = options;
  state->Lock();  // before scanning: nobody appends while we look
  SessionScan scan = ScanSession(state->dir);
  state->manifest = std::move(scan.manifest);
  state->steps = std::move(scan.steps);
  state->recovered = std::move(scan.recovered);
  state->next_index = scan.next_index;
  std::set<fs::path> stale(scan.stale_temporaries.begin(), scan.stale_temporaries.end());
  for (auto& entry : scan.ignored) {
    if (stale.count(entry.path)) {
      fs::remove_all(entry.path, ec);
      entry.reason += ec ? " (could not remove: " + ec.message() + ")" : " (removed)";
    } else {
      entry.reason += " (left in place)";
    }
  }
  state->ignored = std::move(scan.ignored);
  for (const char* sub : {kStepsDir, kAnnotationsDir, "knowledge", "models"}) {
    fs::create_directories(state->dir / sub, ec);
  }
  // Recovered steps go back into the manifest, which is the index again from here on.
  if (!state->recovered.empty()) state->WriteManifest();
  return SessionWriter(std::move(state));
}

int SessionWriter::AppendStep(const StepData& step) {
  State& s = *state_;
  const int index = s.next_index;
  const std::string recorded_at = NowIso8601();
  // Encode (and validate) before touching the disk.
  const EncodedStep encoded = EncodeStep(step, index, recorded_at, s.options.png_compression);

  const fs::path steps_dir = s.dir / kStepsDir;
  const fs::path final_dir = steps_dir / StepName(index);
  const fs::path temp_dir = steps_dir / (StepName(index) + ".tmp-" + std::to_string(::getpid()));
  std::error_code ec;
  fs::create_directories(steps_dir, ec);
  if (fs::exists(final_dir, ec)) {
    Fail(ErrorKind::kIo, final_dir.string(), "step directory already exists (written by whom?)");
  }
  fs::remove_all(temp_dir, ec);
  if (!fs::create_directory(temp_dir, ec) || ec) {
    Fail(ErrorKind::kIo, temp_dir.string(), "cannot create the step directory: " + ec.message());
  }
  try {
    for (const auto& [name, bytes] : encoded.files) {
      WriteNewFile(temp_dir / name, bytes, s.options.durable);
    }
    if (s.options.durable) SyncPath(temp_dir);
    // The commit point: the step exists, complete, from here on.
    if (::rename(temp_dir.c_str(), final_dir.c_str()) != 0) {
      Fail(ErrorKind::kIo, final_dir.string(),
           "cannot rename the step directory into place: " + Errno());
    }
  } catch (...) {
    fs::remove_all(temp_dir, ec);
    throw;
  }
  if (s.options.durable) SyncPath(steps_dir);

  StepEntry entry;
  entry.index = index;
  entry.dir = final_dir;
  entry.recorded_at = recorded_at;
  entry.summary = step.summary.is_null() ? json::object() : step.summary;
  s.steps.push_back(std::move(entry));
  s.next_index = index + 1;
  s.WriteManifest();
  return index;
}

void SessionWriter::SetSettings(const json& settings) {
  if (!settings.is_object())
    Fail(ErrorKind::kInvalid, "SetSettings", "settings must be a JSON object");
  state_->manifest["settings"] = settings;
  state_->WriteManifest();
}

void SessionWriter::SetObjects(const json& objects) {
  if (!objects.is_array()) Fail(ErrorKind::kInvalid, "SetObjects", "objects must be a JSON array");
  state_->manifest["objects"] = objects;
  state_->WriteManifest();
}

void SessionWriter::SetModels(const json& models) {
  if (!models.is_object()) Fail(ErrorKind::kInvalid, "SetModels", "models must be a JSON object");
  state_->manifest["models"] = models;
  state_->WriteManifest();
}

void SessionWriter::WriteAuxFile(const fs::path& relative, std::string_view bytes) {
  const fs::path path = ResolveAuxPath(state_->dir, relative);
  WriteAtomic(path, bytes, state_->options.durable);
}

void SessionWriter::AddAnnotation(int step, const std::string& annotator,
                                  const std::vector<GraspRectangle>& rectangles) {
  State& s = *state_;
  ValidateAnnotator(annotator, "AddAnnotation");
  s.RequireStep(step, "AddAnnotation");
  const std::string text = FormatCornellRectangles(rectangles);  // kInvalid on non-finite corners
  const fs::path path = AnnotationPath(s.dir, step, annotator);
  std::error_code ec;
  bool changed = true;
  if (fs::exists(path, ec)) {
    try {
      changed = !SameRectangles(ReadCornellRectangles(path), rectangles);
    } catch (const Error&) {
      changed = true;  // an unreadable old file: its votes cannot stand either
    }
  }
  if (changed) {
    // Votes name rectangles by index; drop those on the old rectangles first, so a crash in
    // between loses votes rather than attaching them to different rectangles.
    auto votes = ReadVotesFile(s.dir);
    auto it = votes.find(step);
    if (it != votes.end()) {
      auto& list = it->second;
      const size_t before = list.size();
      list.erase(std::remove_if(list.begin(), list.end(),
                                [&](const RectangleVotes& v) { return v.annotator == annotator; }),
                 list.end());
      if (list.size() != before) {
        WriteAtomic(s.dir / kAnnotationsDir / kVotesFile, FormatVotesFile(votes),
                    s.options.durable);
      }
    }
  }
  WriteAtomic(path, text, s.options.durable);
}

void SessionWriter::SetVotes(int step, const std::vector<RectangleVotes>& votes) {
  State& s = *state_;
  s.RequireStep(step, "SetVotes");
  const auto annotations = ScanAnnotations(s.dir);
  const auto found = annotations.find(step);
  std::map<std::string, size_t> counts;
  std::set<std::pair<std::string, int>> seen;
  for (size_t i = 0; i < votes.size(); ++i) {
    const RectangleVotes& vote = votes[i];
    const std::string where =
        "SetVotes: step " + std::to_string(step) + ", vote [" + std::to_string(i) + "]";
    if (found == annotations.end() || !found->second.count(vote.annotator)) {
      Fail(ErrorKind::kInvalid, where,
           "annotator \"" + vote.annotator + "\" has no annotation for this step");
    }
    if (!counts.count(vote.annotator)) {
      counts[vote.annotator] = ReadCornellRectangles(found->second.at(vote.annotator)).size();
    }
    if (vote.rectangle < 0 || static_cast<size_t>(vote.rectangle) >= counts[vote.annotator]) {
      Fail(ErrorKind::kInvalid, where,
           "rectangle " + std::to_string(vote.rectangle) + " does not exist (annotator \"" +
               vote.annotator + "\" has " + std::to_string(counts[vote.annotator]) + ")");
    }
    if (!seen.insert({vote.annotator, vote.rectangle}).second) {
      Fail(ErrorKind::kInvalid, where, "votes for this rectangle are listed twice");
    }
    std::set<std::string> voters;
    for (const auto* side : {&vote.accept, &vote.reject}) {
      for (const auto& voter : *side) {
        CheckVoterName(voter, where);
        if (!voters.insert(voter).second) {
          Fail(ErrorKind::kInvalid, where, "voter \"" + voter + "\" votes twice on one rectangle");
        }
      }
    }
  }
  auto all = ReadVotesFile(s.dir);
  if (votes.empty()) {
    all.erase(step);
  } else {
    all[step] = votes;
  }
  WriteAtomic(s.dir / kAnnotationsDir / kVotesFile, FormatVotesFile(all), s.options.durable);
}

const fs::path& SessionWriter::dir() const { return state_->dir; }
int SessionWriter::next_step() const { return state_->next_index; }
const std::vector<StepEntry>& SessionWriter::steps() const { return state_->steps; }
const std::vector<int>& SessionWriter::recovered() const { return state_->recovered; }
const std::vector<IgnoredEntry>& SessionWriter::ignored() const { return state_->ignored; }

}  // namespace eta
