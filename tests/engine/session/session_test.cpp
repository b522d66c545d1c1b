#include "engine/session/session.hpp"

#include <gtest/gtest.h>
#include <sys/resource.h>
#include <unistd.h>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "engine/core/error.hpp"
#include "engine/core/files.hpp"
#include "engine/dataset/dataset.hpp"
#include "engine/dataset/images.hpp"
#include "engine/dataset/rectangles.hpp"
#include "engine/session/cornell_export.hpp"
#include "tests/engine/session/step_fixture.hpp"

namespace eta {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::DiffStep;
using testing::MakeStep;

class TempDir {
 public:
  TempDir() {
    path_ = fs::temp_directory_path() /
            ("eta_session_test_" + std::to_string(::getpid()) + "_" + std::to_string(counter_++));
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() { fs::remove_all(path_); }
  const fs::path& path() const { return path_; }

 private:
  static inline int counter_ = 0;
  fs::path path_;
};

template <typename F>
void ExpectError(F&& f, ErrorKind kind, std::initializer_list<std::string> parts) {
  try {
    f();
    ADD_FAILURE() << "expected an eta::Error of kind " << ToString(kind);
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), kind) << e.what();
    for (const auto& part : parts) {
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos)
          << "message lacks \"" << part << "\": " << e.what();
    }
  }
}

SessionInfo Info() {
  SessionInfo info;
  info.name = "unit";
  info.seed = 42;
  info.settings = {{"lambda1", 90.0}, {"lambda2", 122.0}, {"epsilon", 4.0}, {"viewpoints", 12}};
  info.objects = json::array({{{"name", "mug"}, {"grasped", false}}});
  info.models = {{"gnet", "ggcnn-cornell"}};
  return info;
}

void WriteText(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
}

std::string ReadText(const fs::path& path) { return ReadFile(path); }

GraspRectangle Rect(double x, double y, double w, double angle) {
  ImageGrasp g;
  g.x = x;
  g.y = y;
  g.width = w;
  g.angle = angle;
  return ToRectangle(g);
}

bool SameRectangles(const std::vector<GraspRectangle>& a, const std::vector<GraspRectangle>& b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    for (int k = 0; k < 4; ++k) {
      if (a[i].corners[k] != b[i].corners[k]) return false;
    }
  }
  return true;
}

// A session with `steps` appended steps (small images, fast).
fs::path MakeSession(const fs::path& dir, int steps, int width = 64, int height = 48) {
  SessionWriter writer =
      SessionWriter::Create(dir, Info(), {.png_compression = 1, .durable = false});
  for (int i = 0; i < steps; ++i) writer.AppendStep(MakeStep(7, i, width, height));
  return dir;
}

// ----------------------------------------------------------------------------------------------
// Writing and reading back

TEST(Session, WritesEveryFileAndReadsBackExactly) {
  TempDir temp;
  const fs::path dir = temp.path() / "s";
  {
    SessionWriter writer = SessionWriter::Create(dir, Info());
    for (int i = 0; i < 6; ++i) EXPECT_EQ(writer.AppendStep(MakeStep(1, i)), i);
    EXPECT_EQ(writer.next_step(), 6);
  }
  for (const char* file :
       {"rgb.png", "depth.png", "depth.tiff", "mask.png", "candidates.json", "step.json"}) {
    EXPECT_TRUE(fs::is_regular_file(dir / "steps" / "0000" / file)) << file;
  }
  EXPECT_FALSE(fs::exists(dir / "steps" / "0004" / "mask.png"));  // step 4 has no mask
  const SessionReader reader = SessionReader::Open(dir);
  EXPECT_EQ(reader.format_version(), kSessionFormatVersion);
  EXPECT_EQ(reader.seed(), 42u);
  EXPECT_EQ(reader.name(), "unit");
  EXPECT_EQ(reader.settings(), Info().settings);
  EXPECT_EQ(reader.objects(), Info().objects);
  EXPECT_EQ(reader.models(), Info().models);
  EXPECT_EQ(reader.tool_version().rfind("eta ", 0), 0u) << reader.tool_version();
  EXPECT_TRUE(reader.recovered().empty());
  EXPECT_TRUE(reader.ignored().empty());
  ASSERT_EQ(reader.steps().size(), 6u);
  for (int i = 0; i < 6; ++i) {
    EXPECT_EQ(reader.steps()[i].index, i);
    EXPECT_EQ(reader.steps()[i].dir, fs::absolute(dir) / "steps" / ("000" + std::to_string(i)));
    const StepData written = MakeStep(1, i);
    const StepData read = reader.LoadStep(i);
    EXPECT_EQ(DiffStep(written, read), "") << "step " << i;
    EXPECT_EQ(read.index, i);
    EXPECT_EQ(read.recorded_at, reader.steps()[i].recorded_at);
    EXPECT_EQ(reader.steps()[i].summary, written.summary);
  }
}

TEST(Session, FilesOnDiskFollowTheDocumentedConventions) {
  TempDir temp;
  const fs::path dir = MakeSession(temp.path() / "s", 1, 64, 48);
  const StepData written = MakeStep(7, 0, 64, 48);
  const fs::path step = dir / "steps" / "0000";
  // rgb.png is a standard PNG: imread gives BGR, so channel order on disk is RGB.
  const cv::Mat bgr = cv::imread((step / "rgb.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(bgr.type(), CV_8UC3);
  EXPECT_EQ(bgr.at<cv::Vec3b>(5, 7)[0], written.rgb.at<cv::Vec3b>(5, 7)[2]);
  EXPECT_EQ(bgr.at<cv::Vec3b>(5, 7)[2], written.rgb.at<cv::Vec3b>(5, 7)[0]);
  // depth.png: uint16 millimetres, 0 where there is no reading (NaN, 0, beyond 65.535 m).
  const cv::Mat mm = cv::imread((step / "depth.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(mm.type(), CV_16UC1);
  int checked = 0;
  for (int r = 0; r < mm.rows; ++r) {
    for (int c = 0; c < mm.cols; ++c) {
      const float d = written.depth.at<float>(r, c);
      const int expected =
          (std::isfinite(d) && d > 0.0f && d < 65.5f) ? std::lround(d * 1000.0f) : 0;
      ASSERT_EQ(mm.at<std::uint16_t>(r, c), expected) << r << "," << c << " depth " << d;
      ++checked;
    }
  }
  EXPECT_EQ(mm.at<std::uint16_t>(0, 0), 0);  // 70 m does not fit: no reading
  // depth.tiff: float32 metres, exact (NaN kept).
  const cv::Mat metres = cv::imread((step / "depth.tiff").string(), cv::IMREAD_UNCHANGED);
  EXPECT_TRUE(testing::SameBytes(metres, written.depth));
  // mask.png: 0 / 255.
  const cv::Mat mask = cv::imread((step / "mask.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(mask.type(), CV_8UC1);
  double lo = 0, hi = 0;
  cv::minMaxLoc(mask, &lo, &hi);
  EXPECT_EQ(lo, 0);
  EXPECT_EQ(hi, 255);
  // step.json holds the caller's metadata under "meta" and names the files.
  const json step_json = json::parse(ReadText(step / "step.json"));
  EXPECT_EQ(step_json.at("meta"), written.meta);
  EXPECT_EQ(step_json.at("width"), 64);
  EXPECT_EQ(step_json.at("height"), 48);
  EXPECT_EQ(step_json.at("files").at("depth_mm"), "depth.png");
  EXPECT_EQ(json::parse(ReadText(step / "candidates.json")), written.candidates);
  const json manifest = json::parse(ReadText(dir / "manifest.json"));
  EXPECT_EQ(manifest.at("format"), "eta-session");
  EXPECT_EQ(manifest.at("steps").at(0).at("dir"), "steps/0000");
}

TEST(Session, RejectsBadStepInputWithoutWritingAnything) {
  TempDir temp;
  const fs::path dir = temp.path() / "s";
  SessionWriter writer = SessionWriter::Create(dir, Info(), {.durable = false});
  StepData good = MakeStep(3, 0, 32, 24);
  StepData bgr_float = good;
  bgr_float.rgb.convertTo(bgr_float.rgb, CV_32FC3);
  ExpectError([&] { writer.AppendStep(bgr_float); }, ErrorKind::kInvalid, {"StepData.rgb"});
  StepData millimetres = good;
  millimetres.depth.convertTo(millimetres.depth, CV_16UC1, 1000.0);
  ExpectError([&] { writer.AppendStep(millimetres); }, ErrorKind::kInvalid, {"StepData.depth"});
  StepData small_depth = good;
  small_depth.depth = cv::Mat::zeros(10, 10, CV_32FC1);
  ExpectError([&] { writer.AppendStep(small_depth); }, ErrorKind::kInvalid,
              {"StepData.depth", "differs from rgb"});
  StepData ids_mask = good;
  ids_mask.mask = cv::Mat::zeros(24, 32, CV_32SC1);
  ExpectError([&] { writer.AppendStep(ids_mask); }, ErrorKind::kInvalid, {"StepData.mask"});
  StepData meta_array = good;
  meta_array.meta = json::array();
  ExpectError([&] { writer.AppendStep(meta_array); }, ErrorKind::kInvalid, {"StepData.meta"});
  StepData bad_utf8 = good;
  bad_utf8.candidates = json::array({std::string("\xff\xfe")});
  ExpectError([&] { writer.AppendStep(bad_utf8); }, ErrorKind::kInvalid, {"candidates"});
  EXPECT_EQ(writer.next_step(), 0);
  EXPECT_TRUE(fs::is_empty(dir / "steps"));
  EXPECT_EQ(writer.AppendStep(good), 0);
}

TEST(Session, CreateRefusesNonEmptyDirectoriesAndExistingSessions) {
  TempDir temp;
  const fs::path stray = temp.path() / "stray";
  fs::create_directories(stray);
  WriteText(stray / "notes.txt", "mine");
  ExpectError([&] { SessionWriter::Create(stray, Info()); }, ErrorKind::kInvalid,
              {stray.string(), "not empty"});
  EXPECT_EQ(ReadText(stray / "notes.txt"), "mine");
  const fs::path existing = MakeSession(temp.path() / "existing", 1);
  ExpectError([&] { SessionWriter::Create(existing, Info()); }, ErrorKind::kInvalid,
              {"already holds a session", "Resume"});
  WriteText(temp.path() / "file", "x");
  ExpectError([&] { SessionWriter::Create(temp.path() / "file", Info()); }, ErrorKind::kInvalid,
              {"not a directory"});
  SessionInfo bad = Info();
  bad.settings = json::array();
  ExpectError([&] { SessionWriter::Create(temp.path() / "bad", bad); }, ErrorKind::kInvalid,
              {"SessionInfo.settings"});
  // An empty directory is fine.
  fs::create_directories(temp.path() / "empty");
  EXPECT_NO_THROW(SessionWriter::Create(temp.path() / "empty", Info()));
}

TEST(Session, ResumeContinuesTheStepIndex) {
  TempDir temp;
  const fs::path dir = MakeSession(temp.path() / "s", 3);
  {
    SessionWriter writer = SessionWriter::Resume(dir, {.durable = false});
    EXPECT_EQ(writer.next_step(), 3);
    EXPECT_EQ(writer.steps().size(), 3u);
    EXPECT_EQ(writer.AppendStep(MakeStep(7, 3, 64, 48)), 3);
    writer.SetObjects(json::array({"mug", "banana"}));
  }
  const SessionReader reader = SessionReader::Open(dir);
  ASSERT_EQ(reader.steps().size(), 4u);
  EXPECT_EQ(reader.objects(), json::array({"mug", "banana"}));
  EXPECT_EQ(reader.settings(), Info().settings);  // kept across the resume
  for (int i = 0; i < 4; ++i) EXPECT_EQ(DiffStep(MakeStep(7, i, 64, 48), reader.LoadStep(i)), "");
  ExpectError([&] { SessionWriter::Resume(temp.path() / "nothing"); }, ErrorKind::kNotFound,
              {"nothing"});
}

TEST(Session, OnlyOneWriterAtATime) {
  TempDir temp;
  const fs::path dir = temp.path() / "s";
  SessionWriter writer = SessionWriter::Create(dir, Info(), {.durable = false});
  ExpectError([&] { SessionWriter::Resume(dir); }, ErrorKind::kResource,
              {"another SessionWriter", std::to_string(::getpid())});
  EXPECT_NO_THROW(SessionReader::Open(dir));    // readers never lock
  { SessionWriter moved = std::move(writer); }  // destroying the owner releases the lock
  EXPECT_NO_THROW(SessionWriter::Resume(dir));
}

TEST(Session, MetadataUpdatesAreValidatedAndPersisted) {
  TempDir temp;
  const fs::path dir = temp.path() / "s";
  SessionWriter writer = SessionWriter::Create(dir, Info(), {.durable = false});
  writer.SetModels({{"gnet", "adapted-obj03"}, {"opnet", "opnet-3"}});
  writer.SetSettings({{"epsilon", 5.0}});
  ExpectError([&] { writer.SetObjects(json::object()); }, ErrorKind::kInvalid, {"array"});
  ExpectError([&] { writer.SetModels(json::array()); }, ErrorKind::kInvalid, {"object"});
  ExpectError([&] { writer.SetSettings(3); }, ErrorKind::kInvalid, {"object"});
  const SessionReader reader = SessionReader::Open(dir);
  EXPECT_EQ(reader.models().at("opnet"), "opnet-3");
  EXPECT_EQ(reader.settings(), json({{"epsilon", 5.0}}));
  EXPECT_GE(reader.updated_at(), reader.created_at());
}

// ----------------------------------------------------------------------------------------------
// Recovery

TEST(Session, RecoversACompleteStepTheManifestMissesAndIgnoresTemporaries) {
  TempDir temp;
  const fs::path dir = MakeSession(temp.path() / "s", 3);
  // A crash between the step rename and the manifest write: the manifest lists steps 0 and 1.
  json manifest = json::parse(ReadText(dir / "manifest.json"));
  manifest["steps"].erase(2);
  WriteText(dir / "manifest.json", manifest.dump(2));
  // A crash while a step was being written, and one while the manifest was.
  fs::copy(dir / "steps" / "0002", dir / "steps" / "0003.tmp-99999");
  fs::remove(dir / "steps" / "0003.tmp-99999" / "step.json");
  WriteText(dir / "manifest.json.tmp.99999", "{\"format\":");
  // Someone's stray file.
  WriteText(dir / "steps" / "README", "hello");

  const SessionReader reader = SessionReader::Open(dir);
  ASSERT_EQ(reader.steps().size(), 3u);
  EXPECT_EQ(reader.recovered(), std::vector<int>{2});
  EXPECT_TRUE(reader.steps()[2].recovered);
  EXPECT_EQ(reader.steps()[2].summary, MakeStep(7, 2, 64, 48).summary);
  EXPECT_EQ(DiffStep(MakeStep(7, 2, 64, 48), reader.LoadStep(2)), "");
  ASSERT_EQ(reader.ignored().size(), 3u);
  std::vector<std::string> ignored;
  for (const auto& entry : reader.ignored()) ignored.push_back(entry.path.filename().string());
  std::sort(ignored.begin(), ignored.end());
  EXPECT_EQ(ignored,
            (std::vector<std::string>{"0003.tmp-99999", "README", "manifest.json.tmp.99999"}));

  {
    SessionWriter writer = SessionWriter::Resume(dir, {.durable = false});
    EXPECT_EQ(writer.recovered(), std::vector<int>{2});
    EXPECT_EQ(writer.next_step(), 3);
    EXPECT_FALSE(fs::exists(dir / "steps" / "0003.tmp-99999"));
    EXPECT_FALSE(fs::exists(dir / "manifest.json.tmp.99999"));
    EXPECT_TRUE(fs::exists(dir / "steps" / "README"));  // not ours: left in place
    EXPECT_EQ(writer.AppendStep(MakeStep(7, 3, 64, 48)), 3);
  }
  const SessionReader after = SessionReader::Open(dir);
  EXPECT_TRUE(after.recovered().empty());  // back in the manifest
  ASSERT_EQ(after.steps().size(), 4u);
  EXPECT_EQ(DiffStep(MakeStep(7, 3, 64, 48), after.LoadStep(3)), "");
}

TEST(Session, AnIncompleteNumberedDirectoryIsIgnoredAndNeverReused) {
  TempDir temp;
  const fs::path dir = MakeSession(temp.path() / "s", 2);
  fs::create_directories(dir / "steps" / "0005");
  WriteText(dir / "steps" / "0005" / "rgb.png", "not really");
  const SessionReader reader = SessionReader::Open(dir);
  EXPECT_EQ(reader.steps().size(), 2u);
  ASSERT_EQ(reader.ignored().size(), 1u);
  EXPECT_NE(reader.ignored()[0].reason.find("step.json"), std::string::npos)
      << reader.ignored()[0].reason;
  SessionWriter writer = SessionWriter::Resume(dir, {.durable = false});
  EXPECT_EQ(writer.next_step(), 6);
  EXPECT_TRUE(fs::exists(dir / "steps" / "0005" / "rgb.png"));
}

// ----------------------------------------------------------------------------------------------
// Bad input on the reading side

TEST(SessionBadInput, MissingManifest) {
  TempDir temp;
  ExpectError([&] { SessionReader::Open(temp.path()); }, ErrorKind::kNotFound,
              {(temp.path() / "manifest.json").string()});
  ExpectError([&] { SessionReader::Open(temp.path() / "absent"); }, ErrorKind::kNotFound,
              {"absent"});
}

TEST(SessionBadInput, TruncatedManifest) {
  TempDir temp;
  const fs::path dir = MakeSession(temp.path() / "s", 1);
  const std::string text = ReadText(dir / "manifest.json");
  WriteText(dir / "manifest.json", text.substr(0, text.size() / 2));
  ExpectError([&] { SessionReader::Open(dir); }, ErrorKind::kParse,
              {"manifest.json", "not valid JSON"});
  WriteText(dir / "manifest.json", "");
  ExpectError([&] { SessionReader::Open(dir); }, ErrorKind::kParse, {"manifest.json", "empty"});
  WriteText(dir / "manifest.json", "[1, 2]");
  ExpectError([&] { SessionReader::Open(dir); }, ErrorKind::kParse,
              {"manifest.json", "JSON object"});
  ExpectError([&] { SessionWriter::Resume(dir); }, ErrorKind::kParse, {"manifest.json"});
}

TEST(SessionBadInput, NewerFormatVersion) {
  TempDir temp;
  const fs::path dir = MakeSession(temp.path() / "s", 1);
  json manifest = json::parse(ReadText(dir / "manifest.json"));
  manifest["format_version"] = kSessionFormatVersion + 1;
  manifest.erase("settings");  // a newer format may have changed anything else
  WriteText(dir / "manifest.json", manifest.dump());
  const std::string expected = "session format " + std::to_string(kSessionFormatVersion + 1) +
                               " is newer than this build supports (" +
                               std::to_string(kSessionFormatVersion) + ")";
  ExpectError([&] { SessionReader::Open(dir); }, ErrorKind::kUnsupported,
              {"manifest.json", expected});
  ExpectError([&] { SessionWriter::Resume(dir); }, ErrorKind::kUnsupported, {expected});
}

TEST(SessionBadInput, MissingOrMistypedManifestFieldsAreNamed) {
  TempDir temp;
  const fs::path dir = MakeSession(temp.path() / "s", 2);
  const json good = json::parse(ReadText(dir / "manifest.json"));
  for (const char* field : {"format", "format_version", "created_at", "updated_at", "tool_version",
                            "name", "seed", "settings", "objects", "models", "steps"}) {
    json manifest = good;
    manifest.erase(field);
    WriteText(dir / "manifest.json", manifest.dump());
    ExpectError([&] { SessionReader::Open(dir); }, ErrorKind::kParse,
                {"manifest.json", std::string("\"") + field + "\"", "missing"});
    manifest[field] = json::array({1});
    if (std::string(field) == "objects" || std::string(field) == "steps") manifest[field] = 3;
    WriteText(dir / "manifest.json", manifest.dump());
    ExpectError([&] { SessionReader::Open(dir); }, ErrorKind::kParse,
                {"manifest.json", std::string("\"") + field + "\""});
  }
  auto expect_step_error = [&](auto edit, const std::string& field) {
    json manifest = good;
    edit(manifest);
    WriteText(dir / "manifest.json", manifest.dump());
    ExpectError([&] { SessionReader::Open(dir); }, ErrorKind::kParse, {"manifest.json", field});
  };
  expect_step_error([](json& m) { m["steps"][1].erase("index"); }, "steps[1].index");
  expect_step_error([](json& m) { m["steps"][1]["index"] = -4; }, "steps[1].index");
  expect_step_error([](json& m) { m["steps"][1]["dir"] = "../../etc"; }, "steps[1].dir");
  expect_step_error(
      [](json& m) {
        m["steps"][1]["index"] = 0;
        m["steps"][1]["dir"] = "steps/0000";
      },
      "listed twice");
  expect_step_error([](json& m) { m["steps"][0].erase("summary"); }, "steps[0].summary");
  expect_step_error([](json& m) { m["format"] = "something-else"; }, "eta-session");
  expect_step_error([](json& m) { m["seed"] = -1; }, "seed");
}

TEST(SessionBadInput, MissingStepFileIsNamed) {
  TempDir temp;
  const fs::path dir = MakeSession(temp.path() / "s", 2);
  for (const char* file :
       {"rgb.png", "depth.png", "depth.tiff", "mask.png", "candidates.json", "step.json"}) {
    const fs::path path = dir / "steps" / "0001" / file;
    const std::string saved = ReadText(path);
    fs::remove(path);
    const SessionReader reader = SessionReader::Open(dir);
    ExpectError([&] { reader.LoadStep(1); }, ErrorKind::kNotFound, {path.string()});
    EXPECT_EQ(DiffStep(MakeStep(7, 0, 64, 48), reader.LoadStep(0)), "");  // others unharmed
    WriteText(path, saved);
  }
  fs::remove_all(dir / "steps" / "0001");
  const SessionReader reader = SessionReader::Open(dir);
  ExpectError([&] { reader.LoadStep(1); }, ErrorKind::kNotFound, {"0001"});
  ExpectError([&] { reader.LoadStep(9); }, ErrorKind::kNotFound, {"step 9", "0..1"});
}

TEST(SessionBadInput, CorruptStepFilesAreNamed) {
  TempDir temp;
  const fs::path dir = MakeSession(temp.path() / "s", 1);
  const fs::path step = dir / "steps" / "0000";
  const SessionReader reader = SessionReader::Open(dir);
  auto expect_corrupt = [&](const char* file, const std::string& bytes,
                            std::initializer_list<std::string> parts) {
    const fs::path path = step / file;
    const std::string saved = ReadText(path);
    WriteText(path, bytes);
    std::vector<std::string> all = {path.string()};
    all.insert(all.end(), parts.begin(), parts.end());
    try {
      reader.LoadStep(0);
      ADD_FAILURE() << "expected an error for corrupt " << file;
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::kParse) << e.what();
      for (const auto& part : all) {
        EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
      }
    }
    WriteText(path, saved);
  };
  const std::string png = ReadText(step / "rgb.png");
  expect_corrupt("rgb.png", png.substr(0, png.size() / 2), {"decode"});
  expect_corrupt("rgb.png", "garbage, not a PNG", {"decode"});
  std::string flipped = png;
  flipped[flipped.size() / 2] ^= 0x5a;  // CRC / zlib check fails
  expect_corrupt("rgb.png", flipped, {});
  expect_corrupt("rgb.png", "", {"empty"});
  const std::string tiff = ReadText(step / "depth.tiff");
  expect_corrupt("depth.tiff", tiff.substr(0, 64), {});
  expect_corrupt("depth.png", ReadText(step / "rgb.png"), {"16-bit"});  // wrong pixel type
  expect_corrupt("mask.png", ReadText(step / "depth.png"), {"8-bit"});
  const std::string step_json = ReadText(step / "step.json");
  expect_corrupt("step.json", step_json.substr(0, step_json.size() - 10), {"not valid JSON"});
  expect_corrupt("step.json", "{\"index\": 3}", {"\"index\"", "expected 0"});
  expect_corrupt("candidates.json", "[{\"x\": ", {"not valid JSON"});
  // A different image size than step.json says.
  cv::Mat small(10, 10, CV_8UC1, cv::Scalar(255));
  std::vector<uchar> bytes;
  cv::imencode(".png", small, bytes);
  expect_corrupt("mask.png", std::string(bytes.begin(), bytes.end()), {"10x10", "64x48"});
  EXPECT_EQ(DiffStep(MakeStep(7, 0, 64, 48), reader.LoadStep(0)), "");  // restored
}

// ----------------------------------------------------------------------------------------------
// Annotations and votes

TEST(SessionAnnotations, RoundTripPerAnnotatorAndMergeByVotes) {
  TempDir temp;
  const fs::path dir = MakeSession(temp.path() / "s", 3);
  const std::vector<GraspRectangle> alice = {Rect(20, 20, 30, 0.3), Rect(40.25, 10.5, 12, -1.2)};
  const std::vector<GraspRectangle> bob = {Rect(30, 25, 20, 1.0)};
  {
    SessionWriter writer = SessionWriter::Resume(dir, {.durable = false});
    writer.AddAnnotation(1, "alice", alice);
    writer.AddAnnotation(1, "bob", bob);
    writer.AddAnnotation(2, "sim-gt", {});
  }
  EXPECT_TRUE(fs::is_regular_file(dir / "annotations" / "0001_alice_cpos.txt"));
  // The file is plain Cornell: 4 lines per rectangle, corners in GraspRectangle order.
  EXPECT_TRUE(
      SameRectangles(ReadCornellRectangles(dir / "annotations" / "0001_alice_cpos.txt"), alice));
  SessionReader reader = SessionReader::Open(dir);
  EXPECT_EQ(reader.AnnotatedSteps(), (std::vector<int>{1, 2}));
  const auto loaded = reader.LoadAnnotations(1);
  ASSERT_EQ(loaded.size(), 2u);
  EXPECT_TRUE(SameRectangles(loaded.at("alice"), alice));
  EXPECT_TRUE(SameRectangles(loaded.at("bob"), bob));
  EXPECT_TRUE(reader.LoadAnnotations(0).empty());
  EXPECT_TRUE(reader.LoadAnnotations(2).at("sim-gt").empty());
  // No votes: every rectangle is ground truth (annotators by name, then file order).
  EXPECT_TRUE(SameRectangles(reader.MergedGroundTruth(1), {alice[0], alice[1], bob[0]}));

  {
    SessionWriter writer = SessionWriter::Resume(dir, {.durable = false});
    writer.SetVotes(1, {{"alice", 0, {"v1", "v2", "v3"}, {}},
                        {"alice", 1, {"v1"}, {"v2", "v3"}},
                        {"bob", 0, {"v2", "v3"}, {"v1"}}});
  }
  reader = SessionReader::Open(dir);
  ASSERT_EQ(reader.LoadVotes(1).size(), 3u);
  EXPECT_EQ(reader.LoadVotes(1)[1].reject, (std::vector<std::string>{"v2", "v3"}));
  EXPECT_TRUE(SameRectangles(reader.MergedGroundTruth(1), {alice[0], bob[0]}));
  EXPECT_TRUE(SameRectangles(reader.MergedGroundTruth(1, 3), {alice[0]}));
  EXPECT_TRUE(SameRectangles(reader.MergedGroundTruth(1, 1), {alice[0], alice[1], bob[0]}));
  EXPECT_TRUE(SameRectangles(reader.MergedGroundTruth(1, 0), {alice[0], alice[1], bob[0]}));
  EXPECT_TRUE(reader.MergedGroundTruth(0).empty());

  // Re-annotating with the same rectangles keeps the votes; different ones drop them.
  {
    SessionWriter writer = SessionWriter::Resume(dir, {.durable = false});
    writer.AddAnnotation(1, "bob", bob);
    EXPECT_EQ(SessionReader::Open(dir).LoadVotes(1).size(), 3u);
    writer.AddAnnotation(1, "alice", {Rect(5, 5, 10, 0.0)});
    const auto votes = SessionReader::Open(dir).LoadVotes(1);
    ASSERT_EQ(votes.size(), 1u);
    EXPECT_EQ(votes[0].annotator, "bob");
    writer.SetVotes(1, {});
    EXPECT_TRUE(SessionReader::Open(dir).LoadVotes(1).empty());
  }
}

TEST(SessionAnnotations, RejectsBadAnnotationsAndVotes) {
  TempDir temp;
  const fs::path dir = MakeSession(temp.path() / "s", 2);
  SessionWriter writer = SessionWriter::Resume(dir, {.durable = false});
  GraspRectangle nan_rectangle = Rect(10, 10, 10, 0);
  nan_rectangle.corners[2].x() = std::nan("");
  ExpectError([&] { writer.AddAnnotation(0, "alice", {nan_rectangle}); }, ErrorKind::kInvalid,
              {"finite"});
  ExpectError([&] { writer.AddAnnotation(7, "alice", {}); }, ErrorKind::kNotFound, {"step 7"});
  ExpectError([&] { writer.AddAnnotation(0, "../evil", {}); }, ErrorKind::kInvalid, {"annotator"});
  ExpectError([&] { writer.AddAnnotation(0, "", {}); }, ErrorKind::kInvalid, {"annotator"});
  writer.AddAnnotation(0, "alice", {Rect(10, 10, 10, 0)});
  ExpectError(
      [&] {
        writer.SetVotes(0, {{"carol", 0, {"v1"}, {}}});
      },
      ErrorKind::kInvalid, {"carol", "no annotation"});
  ExpectError(
      [&] {
        writer.SetVotes(0, {{"alice", 1, {"v1"}, {}}});
      },
      ErrorKind::kInvalid, {"rectangle 1", "has 1"});
  ExpectError(
      [&] {
        writer.SetVotes(0, {{"alice", 0, {"v1"}, {"v1"}}});
      },
      ErrorKind::kInvalid, {"v1", "twice"});
  ExpectError(
      [&] {
        writer.SetVotes(0, {{"alice", 0, {"v1"}, {}}, {"alice", 0, {"v2"}, {}}});
      },
      ErrorKind::kInvalid, {"twice"});
  ExpectError([&] { writer.SetVotes(5, {}); }, ErrorKind::kNotFound, {"step 5"});

  // A Cornell file with a NaN rectangle, written by another tool: the NaN one is skipped.
  WriteText(dir / "annotations" / "0001_legacy_cpos.txt",
            "1 2\n3 4\n5 6\n7 8\nNaN NaN\n1 1\n2 2\n3 3\n");
  const SessionReader reader = SessionReader::Open(dir);
  EXPECT_EQ(reader.LoadAnnotations(1).at("legacy").size(), 1u);
  WriteText(dir / "annotations" / "0001_legacy_cpos.txt", "1 2\n3 4\n5 6\n");
  ExpectError([&] { reader.LoadAnnotations(1); }, ErrorKind::kParse, {"0001_legacy_cpos.txt"});
  WriteText(dir / "annotations" / "votes.json", "{\"format_version\": 1, \"steps\": {\"0\": [{");
  ExpectError([&] { reader.LoadVotes(0); }, ErrorKind::kParse, {"votes.json", "not valid JSON"});
  WriteText(dir / "annotations" / "votes.json",
            "{\"format_version\": 1, \"steps\": {\"0\": [{\"annotator\": \"alice\"}]}}");
  ExpectError([&] { reader.LoadVotes(0); }, ErrorKind::kParse, {"votes.json", "rectangle"});
  WriteText(dir / "annotations" / "votes.json", "{\"format_version\": 9, \"steps\": {}}");
  ExpectError([&] { reader.LoadVotes(0); }, ErrorKind::kUnsupported, {"votes.json", "9"});
}

// ----------------------------------------------------------------------------------------------
// Auxiliary files

TEST(Session, AuxiliaryFilesLiveBelowKnowledgeAndModels) {
  TempDir temp;
  const fs::path dir = temp.path() / "s";
  SessionWriter writer = SessionWriter::Create(dir, Info(), {.durable = false});
  const std::string weights(1000, '\x07');
  writer.WriteAuxFile("models/gnet_object03.pt", weights);
  writer.WriteAuxFile("knowledge/pool/entries.json", "{\"k\": 3}");
  for (const char* bad : {"../outside", "/tmp/absolute", "steps/0000/rgb.png", "manifest.json",
                          "models", "models/../manifest.json", ""}) {
    ExpectError([&] { writer.WriteAuxFile(bad, "x"); }, ErrorKind::kInvalid, {"auxiliary file"});
  }
  const SessionReader reader = SessionReader::Open(dir);
  EXPECT_EQ(reader.ReadAuxFile("models/gnet_object03.pt"), weights);
  EXPECT_EQ(reader.ListAuxFiles(),
            (std::vector<fs::path>{"knowledge/pool/entries.json", "models/gnet_object03.pt"}));
  ExpectError([&] { reader.ReadAuxFile("models/absent.pt"); }, ErrorKind::kNotFound, {"absent.pt"});

  // A checkpoint write cut short leaves a temporary: not listed, and removed by the next writer.
  WriteText(dir / "models" / "gnet_object04.pt.tmp.4242", "half");
  const SessionReader after_crash = SessionReader::Open(dir);
  EXPECT_EQ(after_crash.ListAuxFiles().size(), 2u);
  ASSERT_EQ(after_crash.ignored().size(), 1u);
  EXPECT_EQ(after_crash.ignored()[0].path.filename(), "gnet_object04.pt.tmp.4242");
  { SessionWriter released = std::move(writer); }  // drops the lock
  const SessionWriter resumed = SessionWriter::Resume(dir, {.durable = false});
  EXPECT_FALSE(fs::exists(dir / "models" / "gnet_object04.pt.tmp.4242"));
}

// ----------------------------------------------------------------------------------------------
// Cornell export

TEST(SessionExport, CornellFolderReadsBackWithTheDatasetLoader) {
  TempDir temp;
  const fs::path dir = MakeSession(temp.path() / "s", 3, 80, 60);
  const std::vector<GraspRectangle> alice = {Rect(20, 20, 30, 0.3), Rect(40, 30, 12, -1.2)};
  {
    SessionWriter writer = SessionWriter::Resume(dir, {.durable = false});
    writer.AddAnnotation(0, "alice", alice);
    writer.AddAnnotation(2, "alice", alice);
    writer.SetVotes(2, {{"alice", 1, {"v1", "v2"}, {}}});
  }
  const SessionReader reader = SessionReader::Open(dir);
  const fs::path out = temp.path() / "cornell";
  const CornellExportReport report = ExportCornell(reader, out);
  ASSERT_EQ(report.samples.size(), 3u);
  EXPECT_EQ(report.rectangles, 3);
  EXPECT_EQ(report.without_rectangles, 1);
  EXPECT_TRUE(fs::is_regular_file(out / "00" / "pcd0000r.png"));
  EXPECT_TRUE(fs::is_regular_file(out / "00" / "pcd0002cpos.txt"));
  const json provenance = json::parse(ReadText(out / "eta_export.json"));
  EXPECT_EQ(provenance.at("samples").at(2).at("step"), 2);

  const GraspDataset dataset = GraspDataset::Open(out);
  EXPECT_EQ(dataset.layout(), DatasetLayout::kCornell);
  ASSERT_EQ(dataset.size(), 3u);
  const std::vector<std::vector<GraspRectangle>> expected = {alice, {}, {alice[1]}};
  for (size_t i = 0; i < 3; ++i) {
    const DatasetSample sample = dataset.Load(i, true);
    EXPECT_EQ(sample.name, "pcd000" + std::to_string(i));
    const StepData step = reader.LoadStep(static_cast<int>(i));
    EXPECT_TRUE(testing::SameBytes(sample.rgb, step.rgb)) << i;
    EXPECT_TRUE(testing::SameBytes(sample.depth, step.depth)) << i;
    EXPECT_TRUE(SameRectangles(sample.rectangles, expected[i])) << i;
  }

  ExpectError([&] { ExportCornell(reader, out); }, ErrorKind::kInvalid, {"not empty"});
  const auto only =
      ExportCornell(reader, temp.path() / "annotated", {.min_votes = 2, .annotated_only = true});
  EXPECT_EQ(only.samples.size(), 2u);
  EXPECT_EQ(only.skipped_unannotated, 1);
  EXPECT_NO_THROW(ExportCornell(reader, out, {.overwrite = true}));
}

// Truncates a step's step.json to its first half, as a crash of another tool or a full disk would.
fs::path TruncateStepJson(const fs::path& session, int step) {
  char name[16];
  std::snprintf(name, sizeof(name), "%04d", step);
  const fs::path file = session / "steps" / name / "step.json";
  const std::string text = ReadText(file);
  WriteText(file, text.substr(0, text.size() / 2));
  return file;
}

TEST(SessionExport, DamagedStepsAreSkippedAndReportedTheRestIsExported) {
  TempDir temp;
  const fs::path dir = MakeSession(temp.path() / "s", 4, 80, 60);
  const fs::path damaged_json = TruncateStepJson(dir, 1);
  fs::remove(dir / "steps" / "0003" / "rgb.png");  // a second kind of damage: a missing file

  const SessionReader reader = SessionReader::Open(dir);  // the manifest is intact: it opens
  const std::vector<DamagedStep> damaged = reader.DamagedSteps();
  ASSERT_EQ(damaged.size(), 2u);
  EXPECT_EQ(damaged[0].index, 1);
  EXPECT_EQ(damaged[0].kind, ErrorKind::kParse);
  EXPECT_NE(damaged[0].error.find(damaged_json.string()), std::string::npos) << damaged[0].error;
  EXPECT_EQ(damaged[1].index, 3);
  EXPECT_EQ(damaged[1].kind, ErrorKind::kNotFound);
  EXPECT_NE(damaged[1].error.find("rgb.png"), std::string::npos) << damaged[1].error;

  const fs::path out = temp.path() / "cornell";
  const CornellExportReport report = ExportCornell(reader, out);
  ASSERT_EQ(report.samples.size(), 2u);
  EXPECT_EQ(report.samples[0].step, 0);
  EXPECT_EQ(report.samples[1].step, 2);
  ASSERT_EQ(report.damaged.size(), 2u);
  EXPECT_EQ(report.damaged[0].index, 1);
  EXPECT_NE(report.damaged[0].error.find("step.json"), std::string::npos);
  EXPECT_TRUE(fs::is_regular_file(out / "00" / "pcd0002r.png"));
  EXPECT_FALSE(fs::exists(out / "00" / "pcd0001r.png"));
  EXPECT_FALSE(fs::exists(out / "00" / "pcd0003r.png"));
  const json provenance = json::parse(ReadText(out / "eta_export.json"));
  ASSERT_EQ(provenance.at("damaged_steps").size(), 2u);
  EXPECT_EQ(provenance.at("damaged_steps").at(0).at("step"), 1);
  const StepData intact = reader.LoadStep(2);
  EXPECT_TRUE(testing::SameBytes(ReadRgbImage(out / "00" / "pcd0002r.png"), intact.rgb));

  // Nothing intact left: an error naming every damaged step, and no provenance file.
  TruncateStepJson(dir, 0);
  TruncateStepJson(dir, 2);
  const fs::path none = temp.path() / "none";
  ExpectError([&] { ExportCornell(SessionReader::Open(dir), none); }, ErrorKind::kParse,
              {"nothing exported", "step 0:", "step 1:", "step 2:", "step 3:", "0002"});
  EXPECT_FALSE(fs::exists(none / "eta_export.json"));
}

// Process CPU time (all threads, user + system), ms: unlike wall time it does not grow when other
// processes share the cores.
double ProcessCpuMs() {
  rusage usage{};
  ::getrusage(RUSAGE_SELF, &usage);
  return (usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) * 1e3 +
         (usage.ru_utime.tv_usec + usage.ru_stime.tv_usec) / 1e3;
}

// ----------------------------------------------------------------------------------------------
// Performance (reported, with a loose bound that only catches something badly wrong)

TEST(SessionPerformance, AppendStepAt640x480TakesAFewMilliseconds) {
  StepData step = MakeStep(11, 0);
  std::string source = "synthetic 640x480";
  if (const char* shared = std::getenv("ETA_SHARED_DIR")) {
    const fs::path cornell = fs::path(shared) / "reference" / "cornell";
    if (fs::exists(cornell / "pcd0100r.png")) {
      step.rgb = ReadRgbImage(cornell / "pcd0100r.png");
      step.depth = ReadDepthImage(cornell / "pcd0100d.tiff");
      cv::compare(step.depth, 0.6, step.mask, cv::CMP_LT);
      source = "Cornell pcd0100";
    }
  }
  ASSERT_EQ(step.rgb.size(), cv::Size(640, 480));
  TempDir temp;
  for (const bool durable : {false, true}) {
    for (const int level : {1, 3}) {
      const fs::path dir =
          temp.path() / ("perf_" + std::to_string(durable) + "_" + std::to_string(level));
      SessionWriter writer =
          SessionWriter::Create(dir, Info(), {.png_compression = level, .durable = durable});
      std::vector<double> ms;
      const double cpu_start = ProcessCpuMs();
      for (int i = 0; i < 12; ++i) {
        const auto start = std::chrono::steady_clock::now();
        writer.AppendStep(step);
        ms.push_back(
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
                .count());
      }
      const double cpu_ms = (ProcessCpuMs() - cpu_start) / 12.0;
      std::sort(ms.begin(), ms.end());
      uintmax_t bytes = 0;
      for (const auto& item : fs::directory_iterator(dir / "steps" / "0000")) {
        bytes += fs::file_size(item.path());
      }
      const SessionReader reader = SessionReader::Open(dir);
      const auto load_start = std::chrono::steady_clock::now();
      const StepData loaded = reader.LoadStep(5);
      const double load_ms =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - load_start)
              .count();
      EXPECT_TRUE(testing::SameBytes(loaded.rgb, step.rgb));
      std::printf(
          "[ perf ] %s, png level %d, %s: AppendStep wall median %.1f ms (min %.1f, max %.1f), "
          "CPU %.1f ms; %.0f KiB per step; LoadStep %.1f ms\n",
          source.c_str(), level, durable ? "durable (fsync)" : "no fsync", ms[ms.size() / 2],
          ms.front(), ms.back(), cpu_ms, bytes / 1024.0, load_ms);
      EXPECT_LT(ms[ms.size() / 2], durable ? 500.0 : 250.0);
    }
  }
}

}  // namespace
}  // namespace eta
