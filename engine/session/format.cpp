#include "engine/session/format.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <exception>
#include <functional>
#include <set>

#include "engine/core/error.hpp"
#include "engine/core/files.hpp"
#include "engine/core/limits.hpp"

#ifndef ETA_TOOL_VERSION
#define ETA_TOOL_VERSION "eta (unknown version)"
#endif

namespace eta::session_format {
namespace {

bool AllDigits(std::string_view text) {
  return !text.empty() && text.size() <= 9 &&
         std::all_of(text.begin(), text.end(), [](char c) { return c >= '0' && c <= '9'; });
}

int ToInt(std::string_view digits) {
  int value = 0;
  for (char c : digits) value = value * 10 + (c - '0');
  return value;
}

std::string Quoted(std::string_view field) { return "field \"" + std::string(field) + "\""; }

// Looks up `key`; a missing key is a parse error naming the field and the expected type.
const json& Field(const json& object, const std::string& key, const std::string& where,
                  const std::string& path, const char* expected) {
  const auto it = object.find(key);
  if (it == object.end()) {
    Fail(ErrorKind::kParse, where, Quoted(path) + " is missing (expected " + expected + ")");
  }
  return *it;
}

[[noreturn]] void WrongType(const std::string& where, const std::string& path, const char* expected,
                            const json& value) {
  Fail(ErrorKind::kParse, where,
       Quoted(path) + " must be " + expected + ", got " + std::string(value.type_name()));
}

const json& ObjectField(const json& object, const std::string& key, const std::string& where,
                        const std::string& path) {
  const json& value = Field(object, key, where, path, "an object");
  if (!value.is_object()) WrongType(where, path, "an object", value);
  return value;
}

const json& ArrayField(const json& object, const std::string& key, const std::string& where,
                       const std::string& path) {
  const json& value = Field(object, key, where, path, "an array");
  if (!value.is_array()) WrongType(where, path, "an array", value);
  return value;
}

std::string StringField(const json& object, const std::string& key, const std::string& where,
                        const std::string& path) {
  const json& value = Field(object, key, where, path, "a string");
  if (!value.is_string()) WrongType(where, path, "a string", value);
  return value.get<std::string>();
}

std::int64_t IntField(const json& object, const std::string& key, const std::string& where,
                      const std::string& path, std::int64_t min_value) {
  const json& value = Field(object, key, where, path, "an integer");
  if (!value.is_number_integer()) WrongType(where, path, "an integer", value);
  if (value.is_number_unsigned() && value.get<std::uint64_t>() > 0x7fffffffu) {
    Fail(ErrorKind::kParse, where, Quoted(path) + " is out of range");
  }
  const std::int64_t number = value.get<std::int64_t>();
  if (number < min_value || number > 0x7fffffff) {
    Fail(ErrorKind::kParse, where,
         Quoted(path) + " must be an integer >= " + std::to_string(min_value) + ", got " +
             std::to_string(number));
  }
  return number;
}

std::string EncodeImage(const char* extension, const cv::Mat& image, const std::vector<int>& params,
                        const std::string& what) {
  std::vector<uchar> bytes;
  bool ok = false;
  try {
    ok = cv::imencode(extension, image, bytes, params);
  } catch (const cv::Exception& e) {
    Fail(ErrorKind::kIo, what, std::string("OpenCV could not encode the image: ") + e.what());
  }
  if (!ok) Fail(ErrorKind::kIo, what, "OpenCV could not encode the image");
  return std::string(reinterpret_cast<const char*>(bytes.data()), bytes.size());
}

// Decodes an image file and checks its pixel type and size, naming the file on any failure.
cv::Mat DecodeImage(const fs::path& path, int expected_type, const char* expected, int width,
                    int height) {
  const std::string bytes = ReadFile(path);
  if (bytes.empty()) Fail(ErrorKind::kParse, path.string(), "empty file, expected an image");
  CheckImageHeader(bytes, path.string(), CurrentInputLimits());  // before the decoder allocates
  cv::Mat image;
  try {
    image = cv::imdecode(
        cv::Mat(1, static_cast<int>(bytes.size()), CV_8UC1, const_cast<char*>(bytes.data())),
        cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    Fail(ErrorKind::kParse, path.string(), std::string("cannot decode image: ") + e.what());
  }
  if (image.empty()) {
    Fail(ErrorKind::kParse, path.string(),
         "cannot decode image (corrupt, truncated or not an image)");
  }
  if (image.type() != expected_type) {
    Fail(ErrorKind::kParse, path.string(),
         std::string("expected ") + expected + ", got " + std::to_string(image.channels()) +
             " channel(s) of OpenCV depth " + std::to_string(image.depth()));
  }
  if (image.cols != width || image.rows != height) {
    Fail(ErrorKind::kParse, path.string(),
         "image is " + std::to_string(image.cols) + "x" + std::to_string(image.rows) +
             ", step.json says " + std::to_string(width) + "x" + std::to_string(height));
  }
  return image;
}

// A file name step.json may list: a plain name inside the step directory.
std::string StepFileName(const json& files, const char* role, const std::string& where,
                         bool required) {
  const auto it = files.find(role);
  if (it == files.end()) {
    if (required) {
      Fail(ErrorKind::kParse, where,
           Quoted(std::string("files.") + role) + " is missing (expected a file name)");
    }
    return {};
  }
  if (!it->is_string()) WrongType(where, std::string("files.") + role, "a string", *it);
  const std::string name = it->get<std::string>();
  if (name.empty() || name == "." || name == ".." || name.find('/') != std::string::npos) {
    Fail(ErrorKind::kParse, where,
         Quoted(std::string("files.") + role) + " must be a file name inside the step directory");
  }
  return name;
}

// Runs task(0..count-1) on OpenCV's thread pool; rethrows the failure of the lowest-numbered task
// that failed, so the error reported does not depend on scheduling.
void RunInParallel(int count, const std::function<void(int)>& task) {
  std::vector<std::exception_ptr> failures(static_cast<size_t>(count));
  cv::parallel_for_(
      cv::Range(0, count),
      [&](const cv::Range& range) {
        for (int i = range.start; i < range.end; ++i) {
          try {
            task(i);
          } catch (...) {
            failures[static_cast<size_t>(i)] = std::current_exception();
          }
        }
      },
      count);
  for (const auto& failure : failures) {
    if (failure) std::rethrow_exception(failure);
  }
}

std::vector<RectangleVotes> ParseVotesArray(const json& value, const std::string& where) {
  return VotesFromJson(value, where);
}

void CheckVoterNames(const std::vector<std::string>& names, const std::string& where,
                     const std::string& path) {
  for (const auto& name : names) {
    if (name.empty()) Fail(ErrorKind::kParse, where, Quoted(path) + " holds an empty voter name");
  }
}

}  // namespace

std::string StepName(int index) {
  std::string digits = std::to_string(index);
  if (digits.size() < 4) digits.insert(0, 4 - digits.size(), '0');
  return digits;
}

std::optional<int> ParseStepName(std::string_view name) {
  if (!AllDigits(name)) return std::nullopt;
  return ToInt(name);
}

std::optional<int> ParseStepTempName(std::string_view name) {
  const size_t marker = name.find(".tmp-");
  if (marker == std::string_view::npos) return std::nullopt;
  if (!AllDigits(name.substr(0, marker)) || !AllDigits(name.substr(marker + 5)))
    return std::nullopt;
  return ToInt(name.substr(0, marker));
}

bool IsAtomicTemp(std::string_view name) {
  const size_t marker = name.rfind(".tmp.");
  return marker != std::string_view::npos && marker > 0 && AllDigits(name.substr(marker + 5));
}

std::string NowIso8601() {
  const auto now = std::chrono::system_clock::now();
  const std::time_t seconds = std::chrono::system_clock::to_time_t(now);
  const auto millis =
      std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count() % 1000;
  std::tm utc{};
  gmtime_r(&seconds, &utc);
  char text[40];
  const size_t n = std::strftime(text, sizeof(text), "%Y-%m-%dT%H:%M:%S", &utc);
  std::snprintf(text + n, sizeof(text) - n, ".%03dZ", static_cast<int>(millis));
  return text;
}

std::string BuildToolVersion() { return ETA_TOOL_VERSION; }

std::string Dump(const json& value, std::string_view what) {
  try {
    return value.dump(2) + "\n";
  } catch (const json::exception& e) {
    Fail(ErrorKind::kInvalid, what, std::string("cannot serialise as JSON: ") + e.what());
  }
}

json ReadJsonFile(const fs::path& path) {
  const std::string text = ReadFile(path);
  try {
    return json::parse(text);
  } catch (const json::exception& e) {  // parse_error, or out_of_range for 1e999
    Fail(ErrorKind::kParse, path.string(),
         text.empty() ? std::string("empty file, expected JSON")
                      : std::string("not valid JSON (truncated or corrupt): ") + e.what());
  }
}

std::vector<StepEntry> ValidateManifest(const json& manifest, const fs::path& session,
                                        const std::string& where) {
  if (!manifest.is_object()) {
    Fail(ErrorKind::kParse, where,
         std::string("expected a JSON object, got ") + manifest.type_name());
  }
  const std::string format = StringField(manifest, "format", where, "format");
  if (format != kFormatName) {
    Fail(ErrorKind::kParse, where,
         Quoted("format") + " is \"" + format + "\", expected \"" + kFormatName + "\"");
  }
  const std::int64_t version = IntField(manifest, "format_version", where, "format_version", 1);
  if (version > kSessionFormatVersion) {
    Fail(ErrorKind::kUnsupported, where,
         "session format " + std::to_string(version) + " is newer than this build supports (" +
             std::to_string(kSessionFormatVersion) + ")");
  }
  StringField(manifest, "created_at", where, "created_at");
  StringField(manifest, "updated_at", where, "updated_at");
  StringField(manifest, "tool_version", where, "tool_version");
  StringField(manifest, "name", where, "name");
  const json& seed = Field(manifest, "seed", where, "seed", "a non-negative integer");
  if (!seed.is_number_unsigned() && !(seed.is_number_integer() && seed.get<std::int64_t>() >= 0)) {
    WrongType(where, "seed", "a non-negative integer", seed);
  }
  ObjectField(manifest, "settings", where, "settings");
  ArrayField(manifest, "objects", where, "objects");
  ObjectField(manifest, "models", where, "models");
  const json& steps = ArrayField(manifest, "steps", where, "steps");
  std::vector<StepEntry> entries;
  std::set<int> seen;
  for (size_t i = 0; i < steps.size(); ++i) {
    const std::string path = "steps[" + std::to_string(i) + "]";
    const json& step = steps[i];
    if (!step.is_object()) WrongType(where, path, "an object", step);
    StepEntry entry;
    entry.index = static_cast<int>(IntField(step, "index", where, path + ".index", 0));
    const std::string dir = StringField(step, "dir", where, path + ".dir");
    const std::string expected_dir = std::string(kStepsDir) + "/" + StepName(entry.index);
    if (dir != expected_dir) {
      Fail(ErrorKind::kParse, where,
           Quoted(path + ".dir") + " is \"" + dir + "\", expected \"" + expected_dir + "\"");
    }
    if (!seen.insert(entry.index).second) {
      Fail(ErrorKind::kParse, where,
           Quoted(path + ".index") + ": step " + std::to_string(entry.index) + " is listed twice");
    }
    entry.dir = session / kStepsDir / StepName(entry.index);
    entry.recorded_at = StringField(step, "recorded_at", where, path + ".recorded_at");
    entry.summary = ObjectField(step, "summary", where, path + ".summary");
    entries.push_back(std::move(entry));
  }
  std::sort(entries.begin(), entries.end(),
            [](const StepEntry& a, const StepEntry& b) { return a.index < b.index; });
  return entries;
}

json StepEntryToJson(const StepEntry& entry) {
  return {{"index", entry.index},
          {"dir", std::string(kStepsDir) + "/" + StepName(entry.index)},
          {"recorded_at", entry.recorded_at},
          {"summary", entry.summary}};
}

EncodedStep EncodeStep(const StepData& step, int index, const std::string& recorded_at,
                       int png_compression) {
  const std::string where = "StepData";
  if (step.rgb.empty() || step.rgb.type() != CV_8UC3) {
    Fail(ErrorKind::kInvalid, where + ".rgb", "must be a non-empty CV_8UC3 image (RGB order)");
  }
  if (step.depth.empty() || step.depth.type() != CV_32FC1) {
    Fail(ErrorKind::kInvalid, where + ".depth", "must be a non-empty CV_32FC1 image in metres");
  }
  if (step.depth.size() != step.rgb.size()) {
    Fail(ErrorKind::kInvalid, where + ".depth",
         "size " + std::to_string(step.depth.cols) + "x" + std::to_string(step.depth.rows) +
             " differs from rgb " + std::to_string(step.rgb.cols) + "x" +
             std::to_string(step.rgb.rows));
  }
  if (!step.mask.empty() && (step.mask.type() != CV_8UC1 || step.mask.size() != step.rgb.size())) {
    Fail(ErrorKind::kInvalid, where + ".mask",
         "must be empty or a CV_8UC1 image the size of rgb (nonzero = object)");
  }
  if (!step.meta.is_object() && !step.meta.is_null()) {
    Fail(ErrorKind::kInvalid, where + ".meta", "must be a JSON object");
  }
  if (!step.summary.is_object() && !step.summary.is_null()) {
    Fail(ErrorKind::kInvalid, where + ".summary", "must be a JSON object");
  }
  if (png_compression < 0 || png_compression > 9) {
    Fail(ErrorKind::kInvalid, "SessionWriterOptions.png_compression", "must be in 0..9");
  }
  // Level 1 leaves the parameters empty: OpenCV then takes its speed-tuned path (zlib level 1, RLE
  // strategy, SUB filter only), about twice as fast as an explicit level 1 with libpng's adaptive
  // filter search, and smaller on camera images.
  const std::vector<int> png = png_compression == 1
                                   ? std::vector<int>{}
                                   : std::vector<int>{cv::IMWRITE_PNG_COMPRESSION, png_compression};

  // The images are independent: encode them in parallel (the PNG deflate dominates).
  std::string rgb_png, depth_png, depth_tiff, mask_png;
  RunInParallel(3, [&](int task) {
    if (task == 0) {
      cv::Mat bgr;
      cv::cvtColor(step.rgb, bgr, cv::COLOR_RGB2BGR);
      rgb_png = EncodeImage(".png", bgr, png, "rgb.png");
    } else if (task == 1) {
      // Millimetres; no reading (non-finite, <= 0, or beyond uint16) -> 0.
      cv::Mat millimetres(step.depth.size(), CV_16UC1);
      for (int r = 0; r < step.depth.rows; ++r) {
        const float* in = step.depth.ptr<float>(r);
        std::uint16_t* out = millimetres.ptr<std::uint16_t>(r);
        for (int c = 0; c < step.depth.cols; ++c) {
          const float mm = in[c] * 1000.0f;
          out[c] = (std::isfinite(mm) && mm >= 0.5f && mm < 65535.5f)
                       ? static_cast<std::uint16_t>(std::lround(mm))
                       : 0;
        }
      }
      depth_png = EncodeImage(".png", millimetres, png, "depth.png");
    } else {
      // Uncompressed float TIFF: exact, and LZW barely shrinks noisy float depth.
      depth_tiff =
          EncodeImage(".tiff", step.depth, {cv::IMWRITE_TIFF_COMPRESSION, 1}, "depth.tiff");
      if (!step.mask.empty()) {
        cv::Mat binary;
        cv::compare(step.mask, 0, binary, cv::CMP_NE);  // 0 / 255
        mask_png = EncodeImage(".png", binary, png, "mask.png");
      }
    }
  });

  EncodedStep encoded;
  encoded.files.emplace_back("rgb.png", std::move(rgb_png));
  encoded.files.emplace_back("depth.png", std::move(depth_png));
  encoded.files.emplace_back("depth.tiff", std::move(depth_tiff));
  json files = {{"rgb", "rgb.png"},
                {"depth_mm", "depth.png"},
                {"depth_m", "depth.tiff"},
                {"candidates", "candidates.json"}};
  if (!step.mask.empty()) {
    encoded.files.emplace_back("mask.png", std::move(mask_png));
    files["mask"] = "mask.png";
  }
  encoded.files.emplace_back("candidates.json", Dump(step.candidates, where + ".candidates"));

  const json step_json = {
      {"index", index},
      {"recorded_at", recorded_at},
      {"width", step.rgb.cols},
      {"height", step.rgb.rows},
      {"depth_mm_scale_m", 0.001},
      {"files", files},
      {"summary", step.summary.is_null() ? json::object() : step.summary},
      {"meta", step.meta.is_null() ? json::object() : step.meta},
  };
  encoded.files.emplace_back(kStepFile, Dump(step_json, where + ".meta"));
  return encoded;
}

json ReadStepJson(const fs::path& step_dir, int index) {
  const fs::path path = step_dir / kStepFile;
  const json step = ReadJsonFile(path);
  const std::string where = path.string();
  if (!step.is_object()) {
    Fail(ErrorKind::kParse, where, std::string("expected a JSON object, got ") + step.type_name());
  }
  const std::int64_t recorded_index = IntField(step, "index", where, "index", 0);
  if (recorded_index != index) {
    Fail(ErrorKind::kParse, where,
         Quoted("index") + " is " + std::to_string(recorded_index) + ", expected " +
             std::to_string(index) + " (the directory name)");
  }
  StringField(step, "recorded_at", where, "recorded_at");
  const std::int64_t width = IntField(step, "width", where, "width", 1);
  const std::int64_t height = IntField(step, "height", where, "height", 1);
  CheckImagePixels(static_cast<std::uint64_t>(width), static_cast<std::uint64_t>(height), where,
                   CurrentInputLimits());
  const json& files = ObjectField(step, "files", where, "files");
  for (const char* role : {"rgb", "depth_mm", "depth_m", "candidates"}) {
    StepFileName(files, role, where, true);
  }
  StepFileName(files, "mask", where, false);
  ObjectField(step, "summary", where, "summary");
  ObjectField(step, "meta", where, "meta");
  return step;
}

void CheckStepFilesExist(const fs::path& step_dir, const json& step_json) {
  for (const auto& [role, name] : step_json.at("files").items()) {
    const fs::path path = step_dir / name.get<std::string>();
    std::error_code ec;
    if (!fs::is_regular_file(path, ec)) {
      Fail(ErrorKind::kNotFound, path.string(), "file listed in step.json does not exist");
    }
  }
}

StepData DecodeStep(const fs::path& step_dir, int index) {
  std::error_code ec;
  if (!fs::is_directory(step_dir, ec)) {
    Fail(ErrorKind::kNotFound, step_dir.string(), "step directory does not exist");
  }
  const json step_json = ReadStepJson(step_dir, index);
  const std::string where = (step_dir / kStepFile).string();
  const json& files = step_json.at("files");
  const int width = step_json.at("width").get<int>();
  const int height = step_json.at("height").get<int>();

  StepData step;
  step.index = index;
  step.recorded_at = step_json.at("recorded_at").get<std::string>();
  step.summary = step_json.at("summary");
  step.meta = step_json.at("meta");
  const fs::path rgb_path = step_dir / StepFileName(files, "rgb", where, true);
  const fs::path depth_path = step_dir / StepFileName(files, "depth_m", where, true);
  const fs::path millimetre_path = step_dir / StepFileName(files, "depth_mm", where, true);
  const std::string mask_name = StepFileName(files, "mask", where, false);
  RunInParallel(mask_name.empty() ? 3 : 4, [&](int task) {
    if (task == 0) {
      const cv::Mat bgr =
          DecodeImage(rgb_path, CV_8UC3, "an 8-bit 3-channel colour PNG", width, height);
      cv::cvtColor(bgr, step.rgb, cv::COLOR_BGR2RGB);
    } else if (task == 1) {
      step.depth = DecodeImage(depth_path, CV_32FC1, "a single-channel float32 TIFF (metres)",
                               width, height);
    } else if (task == 2) {
      // depth.png carries the same depth for other tools; decode it so a corrupt copy is reported.
      DecodeImage(millimetre_path, CV_16UC1, "a single-channel 16-bit PNG (millimetres)", width,
                  height);
    } else {
      step.mask =
          DecodeImage(step_dir / mask_name, CV_8UC1, "an 8-bit single-channel PNG", width, height);
    }
  });
  step.candidates = ReadJsonFile(step_dir / StepFileName(files, "candidates", where, true));
  return step;
}

SessionScan ScanSession(const fs::path& session) {
  const fs::path manifest_path = session / kManifestFile;
  std::error_code ec;
  if (!fs::exists(session, ec)) {
    Fail(ErrorKind::kNotFound, session.string(), "session directory does not exist");
  }
  if (!fs::exists(manifest_path, ec)) {
    Fail(ErrorKind::kNotFound, manifest_path.string(),
         "no session manifest (not a session directory, or it was never completed)");
  }
  SessionScan scan;
  scan.manifest = ReadJsonFile(manifest_path);
  scan.steps = ValidateManifest(scan.manifest, session, manifest_path.string());
  std::set<int> listed;
  int highest = -1;
  for (const auto& entry : scan.steps) {
    listed.insert(entry.index);
    highest = std::max(highest, entry.index);
  }

  for (const auto& item : fs::directory_iterator(session, ec)) {
    const std::string name = item.path().filename().string();
    if (IsAtomicTemp(name)) {
      scan.ignored.push_back({item.path(), "unfinished atomic write (temporary file)"});
      scan.stale_temporaries.push_back(item.path());
    }
  }
  for (const char* sub : {kAnnotationsDir, "knowledge", "models"}) {
    const fs::path base = session / sub;
    if (!fs::is_directory(base, ec)) continue;
    for (const auto& item : fs::recursive_directory_iterator(base, ec)) {
      if (item.is_regular_file(ec) && IsAtomicTemp(item.path().filename().string())) {
        scan.ignored.push_back({item.path(), "unfinished atomic write (temporary file)"});
        scan.stale_temporaries.push_back(item.path());
      }
    }
  }

  const fs::path steps_dir = session / kStepsDir;
  if (fs::is_directory(steps_dir, ec)) {
    std::vector<fs::path> items;
    for (const auto& item : fs::directory_iterator(steps_dir, ec)) items.push_back(item.path());
    std::sort(items.begin(), items.end());
    for (const auto& path : items) {
      const std::string name = path.filename().string();
      const bool is_dir = fs::is_directory(path, ec);
      if (const auto index = ParseStepName(name); index && is_dir) {
        highest = std::max(highest, *index);
        if (listed.count(*index)) continue;
        // A step directory exists only after all its files were written; check anyway, since
        // anyone can edit a directory.
        try {
          const json step_json = ReadStepJson(path, *index);
          CheckStepFilesExist(path, step_json);
          StepEntry entry;
          entry.index = *index;
          entry.dir = path;
          entry.recorded_at = step_json.at("recorded_at").get<std::string>();
          entry.summary = step_json.at("summary");
          entry.recovered = true;
          scan.steps.push_back(std::move(entry));
          scan.recovered.push_back(*index);
        } catch (const Error& e) {
          scan.ignored.push_back(
              {path, std::string("incomplete step directory not in the manifest: ") + e.what()});
        }
      } else if (ParseStepTempName(name) && is_dir) {
        scan.ignored.push_back({path, "unfinished step write (temporary directory)"});
        scan.stale_temporaries.push_back(path);
      } else {
        scan.ignored.push_back({path, "not a step directory"});
      }
    }
  }
  std::sort(scan.steps.begin(), scan.steps.end(),
            [](const StepEntry& a, const StepEntry& b) { return a.index < b.index; });
  scan.next_index = highest + 1;
  return scan;
}

void ValidateAnnotator(const std::string& annotator, std::string_view where) {
  const bool ok = !annotator.empty() && annotator.size() <= 64 && annotator.front() != '.' &&
                  std::all_of(annotator.begin(), annotator.end(), [](char c) {
                    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') ||
                           (c >= '0' && c <= '9') || c == '.' || c == '-' || c == '_';
                  });
  if (!ok) {
    Fail(ErrorKind::kInvalid, where,
         "annotator \"" + annotator +
             "\" must be 1-64 letters, digits, '.', '-' or '_' and not start with '.'");
  }
}

fs::path AnnotationPath(const fs::path& session, int step, const std::string& annotator) {
  return session / kAnnotationsDir / (StepName(step) + "_" + annotator + kCposSuffix);
}

std::map<int, std::map<std::string, fs::path>> ScanAnnotations(const fs::path& session) {
  std::map<int, std::map<std::string, fs::path>> found;
  const fs::path dir = session / kAnnotationsDir;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return found;
  const std::string suffix = kCposSuffix;
  for (const auto& item : fs::directory_iterator(dir, ec)) {
    const std::string name = item.path().filename().string();
    if (name.size() <= suffix.size() ||
        name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0) {
      continue;
    }
    const size_t underscore = name.find('_');
    const auto step = ParseStepName(std::string_view(name).substr(0, underscore));
    if (!step || underscore + suffix.size() >= name.size()) continue;
    const std::string annotator =
        name.substr(underscore + 1, name.size() - suffix.size() - underscore - 1);
    try {
      ValidateAnnotator(annotator, name);
    } catch (const Error&) {
      continue;  // not a file this format writes
    }
    found[*step][annotator] = item.path();
  }
  return found;
}

std::map<int, std::vector<RectangleVotes>> ReadVotesFile(const fs::path& session) {
  std::map<int, std::vector<RectangleVotes>> votes;
  const fs::path path = session / kAnnotationsDir / kVotesFile;
  std::error_code ec;
  if (!fs::exists(path, ec)) return votes;
  const json file = ReadJsonFile(path);
  const std::string where = path.string();
  if (!file.is_object()) {
    Fail(ErrorKind::kParse, where, std::string("expected a JSON object, got ") + file.type_name());
  }
  const std::int64_t version = IntField(file, "format_version", where, "format_version", 1);
  if (version > kSessionFormatVersion) {
    Fail(ErrorKind::kUnsupported, where,
         "session format " + std::to_string(version) + " is newer than this build supports (" +
             std::to_string(kSessionFormatVersion) + ")");
  }
  const json& steps = ObjectField(file, "steps", where, "steps");
  for (const auto& [key, value] : steps.items()) {
    const auto step = ParseStepName(key);
    if (!step) {
      Fail(ErrorKind::kParse, where, Quoted("steps") + " key \"" + key + "\" is not a step index");
    }
    votes[*step] = ParseVotesArray(value, where + ": steps." + key);
  }
  return votes;
}

std::string FormatVotesFile(const std::map<int, std::vector<RectangleVotes>>& votes) {
  json steps = json::object();
  for (const auto& [step, list] : votes) {
    if (!list.empty()) steps[std::to_string(step)] = ToJson(list);
  }
  return Dump(json{{"format_version", kSessionFormatVersion}, {"steps", steps}}, kVotesFile);
}

fs::path ResolveAuxPath(const fs::path& session, const fs::path& relative) {
  const std::string where = "auxiliary file \"" + relative.string() + "\"";
  if (relative.empty() || relative.is_absolute()) {
    Fail(ErrorKind::kInvalid, where, "must be a relative path below knowledge/ or models/");
  }
  std::vector<std::string> parts;
  for (const auto& part : relative) {
    const std::string text = part.string();
    if (text.empty() || text == ".") continue;
    if (text == "..") Fail(ErrorKind::kInvalid, where, "must not contain \"..\"");
    parts.push_back(text);
  }
  if (parts.size() < 2 || (parts[0] != "knowledge" && parts[0] != "models")) {
    Fail(ErrorKind::kInvalid, where, "must name a file below knowledge/ or models/");
  }
  fs::path resolved = session;
  for (const auto& part : parts) resolved /= part;
  return resolved;
}

}  // namespace eta::session_format

namespace eta {

nlohmann::json ToJson(const std::vector<RectangleVotes>& votes) {
  nlohmann::json list = nlohmann::json::array();
  for (const auto& vote : votes) {
    list.push_back({{"annotator", vote.annotator},
                    {"rectangle", vote.rectangle},
                    {"accept", vote.accept},
                    {"reject", vote.reject}});
  }
  return list;
}

std::vector<RectangleVotes> VotesFromJson(const nlohmann::json& value,
                                          std::string_view where_view) {
  const std::string where(where_view);
  if (!value.is_array()) {
    Fail(ErrorKind::kParse, where, std::string("votes must be an array, got ") + value.type_name());
  }
  std::vector<RectangleVotes> votes;
  for (size_t i = 0; i < value.size(); ++i) {
    const std::string path = std::string("[").append(std::to_string(i)).append("]");
    const auto& item = value[i];
    if (!item.is_object()) {
      Fail(ErrorKind::kParse, where, "field \"" + path + "\" must be an object");
    }
    RectangleVotes vote;
    auto string_field = [&](const char* key) {
      const auto it = item.find(key);
      if (it == item.end() || !it->is_string()) {
        Fail(ErrorKind::kParse, where,
             "field \"" + path + "." + key + "\" is missing or not a string");
      }
      return it->get<std::string>();
    };
    auto names_field = [&](const char* key) {
      const auto it = item.find(key);
      std::vector<std::string> names;
      if (it == item.end()) return names;  // no voters on that side
      if (!it->is_array()) {
        Fail(ErrorKind::kParse, where, "field \"" + path + "." + key + "\" must be an array");
      }
      for (const auto& name : *it) {
        if (!name.is_string()) {
          Fail(ErrorKind::kParse, where,
               "field \"" + path + "." + key + "\" must hold voter names (strings)");
        }
        names.push_back(name.get<std::string>());
      }
      return names;
    };
    vote.annotator = string_field("annotator");
    const auto rectangle = item.find("rectangle");
    if (rectangle == item.end() || !rectangle->is_number_integer() ||
        rectangle->get<std::int64_t>() < 0 || rectangle->get<std::int64_t>() > 0x7fffffff) {
      Fail(ErrorKind::kParse, where,
           "field \"" + path + ".rectangle\" is missing or not a non-negative integer");
    }
    vote.rectangle = rectangle->get<int>();
    vote.accept = names_field("accept");
    vote.reject = names_field("reject");
    session_format::CheckVoterNames(vote.accept, where, path + ".accept");
    session_format::CheckVoterNames(vote.reject, where, path + ".reject");
    votes.push_back(std::move(vote));
  }
  return votes;
}

}  // namespace eta
