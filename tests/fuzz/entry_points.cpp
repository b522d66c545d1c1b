#include "tests/fuzz/entry_points.hpp"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "engine/assess/settings.hpp"
#include "engine/core/error.hpp"
#include "engine/core/files.hpp"
#include "engine/dataset/images.hpp"
#include "engine/dataset/rectangles.hpp"
#include "engine/explore/viewpoints.hpp"
#include "engine/gnet/state_dict.hpp"
#if ETA_FUZZ_WITH_LOOP
#include "engine/loop/exploration_loop.hpp"
#endif
#include "engine/session/session.hpp"
#include "sim/assets/catalogue.hpp"
#include "sim/assets/mesh_io.hpp"

namespace eta::fuzz {
namespace {
namespace fs = std::filesystem;

// A broken invariant is a bug even when nothing crashed: say which and abort (a libFuzzer crash).
void Check(bool ok, const char* what) {
  if (!ok) {
    std::fprintf(stderr, "fuzz invariant violated: %s\n", what);
    std::abort();
  }
}

// Per-process scratch space (libFuzzer's -fork/-jobs run several processes).
const fs::path& Scratch() {
  static const fs::path dir = [] {
    const fs::path path = fs::temp_directory_path() / ("eta-fuzz-" + std::to_string(::getpid()));
    fs::create_directories(path);
    return path;
  }();
  return dir;
}

void WriteBytes(const fs::path& path, std::string_view bytes) {
  std::FILE* file = std::fopen(path.c_str(), "wb");
  Check(file != nullptr, "cannot write a scratch file");
  if (!bytes.empty()) std::fwrite(bytes.data(), 1, bytes.size(), file);
  std::fclose(file);
}

template <typename Parse>
void ExpectOnlyEtaErrors(Parse&& parse) {
  try {
    parse();
  } catch (const Error& e) {
    // The documented outcome for bad input; ETA_FUZZ_VERBOSE=1 shows it (to check the seeds).
    if (std::getenv("ETA_FUZZ_VERBOSE")) std::fprintf(stderr, "eta::Error: %s\n", e.what());
  }
}

// --- text grasp files ------------------------------------------------------------------------

void CornellRectangles(std::string_view bytes) {
  ExpectOnlyEtaErrors([&] {
    const auto rectangles = ParseCornellRectangles(bytes, "fuzz_cpos.txt");
    // Whatever was accepted is finite and reads back exactly as written.
    const auto again = ParseCornellRectangles(FormatCornellRectangles(rectangles), "round-trip");
    Check(again.size() == rectangles.size(), "Cornell round-trip changed the rectangle count");
    for (size_t i = 0; i < again.size(); ++i) {
      for (int k = 0; k < 4; ++k) {
        Check(again[i].corners[k] == rectangles[i].corners[k],
              "Cornell round-trip changed a corner");
      }
    }
  });
}

void JacquardGrasps(std::string_view bytes) {
  ExpectOnlyEtaErrors([&] {
    const auto grasps = ParseJacquardGrasps(bytes, "fuzz_grasps.txt");
    const auto again = ParseJacquardGrasps(FormatJacquardGrasps(grasps), "round-trip");
    Check(again.size() == grasps.size(), "Jacquard round-trip changed the grasp count");
    for (size_t i = 0; i < again.size(); ++i) {
      Check(again[i].x == grasps[i].x && again[i].y == grasps[i].y &&
                again[i].theta_deg == grasps[i].theta_deg &&
                again[i].opening == grasps[i].opening && again[i].jaw == grasps[i].jaw,
            "Jacquard round-trip changed a value");
      ToImageGrasp(grasps[i]);
    }
  });
}

// --- images ----------------------------------------------------------------------------------

void DepthImage(std::string_view bytes) {
  const fs::path path = Scratch() / "image.tiff";
  WriteBytes(path, bytes);
  ExpectOnlyEtaErrors([&] {
    const cv::Mat depth = ReadDepthImage(path);
    Check(depth.type() == CV_32FC1 && !depth.empty(),
          "ReadDepthImage returned a non-CV_32FC1 image");
  });
  ExpectOnlyEtaErrors([&] {
    const cv::Mat rgb = ReadRgbImage(path);
    Check(rgb.type() == CV_8UC3 && !rgb.empty(), "ReadRgbImage returned a non-CV_8UC3 image");
  });
}

// --- sessions --------------------------------------------------------------------------------

// A valid session with one small step (and a mask), made once per process; each input replaces
// one of its files and the session is read back through SessionReader.
fs::path SessionTemplate(const char* name) {
  const fs::path dir = Scratch() / name;
  if (fs::exists(dir / "manifest.json")) return dir;
  fs::remove_all(dir);
  SessionInfo info;
  info.settings = {{"epsilon", 4.0}};
  info.seed = 7;
  info.name = "fuzz";
  SessionWriterOptions options;
  options.durable = false;
  SessionWriter writer = SessionWriter::Create(dir, info, options);
  StepData step;
  step.rgb = cv::Mat(6, 8, CV_8UC3, cv::Scalar(10, 20, 30));
  step.depth = cv::Mat(6, 8, CV_32FC1, cv::Scalar(0.4f));
  step.mask = cv::Mat(6, 8, CV_8UC1, cv::Scalar(0));
  step.mask.at<std::uint8_t>(2, 3) = 255;
  step.candidates = nlohmann::json::array({{{"x", 3}, {"y", 2}, {"score", 4.5}}});
  step.meta = {{"viewpoint", 0}};
  step.summary = {{"kind", "view"}};
  writer.AppendStep(step);
  writer.AppendStep(step);
  return dir;
}

void ReadWholeSession(const fs::path& dir) {
  ExpectOnlyEtaErrors([&] {
    const SessionReader reader = SessionReader::Open(dir);
    reader.name();
    reader.seed();
    reader.created_at();
    for (size_t i = 0; i < reader.steps().size() && i < 4; ++i) {
      ExpectOnlyEtaErrors([&] {
        const StepData step = reader.LoadStep(reader.steps()[i].index);
        Check(step.rgb.type() == CV_8UC3 && step.depth.type() == CV_32FC1 &&
                  step.rgb.size() == step.depth.size(),
              "LoadStep returned images of the wrong type or size");
      });
    }
  });
}

void SessionManifest(std::string_view bytes) {
  const fs::path dir = SessionTemplate("session-manifest");
  WriteBytes(dir / "manifest.json", bytes);
  ReadWholeSession(dir);
}

// step.json of step 1, which the manifest lists; step 0 stays intact and must stay readable.
void SessionStep(std::string_view bytes) {
  const fs::path dir = SessionTemplate("session-step");
  WriteBytes(dir / "steps" / "0001" / "step.json", bytes);
  ReadWholeSession(dir);
  ExpectOnlyEtaErrors([&] {
    const SessionReader reader = SessionReader::Open(dir);
    try {
      reader.LoadStep(0);
    } catch (const Error& e) {
      std::fprintf(stderr, "%s\n", e.what());
      Check(false, "a bad step 1 made step 0 unreadable");
    }
  });
}

void SessionCandidates(std::string_view bytes) {
  const fs::path dir = SessionTemplate("session-candidates");
  WriteBytes(dir / "steps" / "0000" / "candidates.json", bytes);
  ReadWholeSession(dir);
}

// --- assets ----------------------------------------------------------------------------------

constexpr const char* kTetrahedronObj =
    "v 0 0 0\nv 0.05 0 0\nv 0 0.05 0\nv 0 0 0.05\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";

void CatalogueTarget(std::string_view bytes) {
  const fs::path dir = Scratch() / "catalogue";
  if (!fs::exists(dir / "m.obj")) {
    fs::create_directories(dir);
    WriteBytes(dir / "m.obj", kTetrahedronObj);
  }
  WriteBytes(dir / "catalogue.json", bytes);
  ExpectOnlyEtaErrors([&] {
    const sim::ObjectCatalogue catalogue = sim::ObjectCatalogue::Load(dir / "catalogue.json");
    Check(catalogue.size() > 0, "a loaded catalogue is empty");
    // What was accepted serialises and reads back the same.
    WriteBytes(dir / "again.json", catalogue.ToJson(dir));
    const sim::ObjectCatalogue again = sim::ObjectCatalogue::Load(dir / "again.json");
    Check(again.ToJson(dir) == catalogue.ToJson(dir), "catalogue round-trip differs");
  });
}

// The first byte picks the format (assimp picks the importer by extension).
void Mesh(std::string_view bytes) {
  static const char* const kExtensions[] = {".obj", ".stl", ".ply", ".off"};
  const char* extension = kExtensions[bytes.empty() ? 0 : static_cast<unsigned char>(bytes[0]) % 4];
  if (!bytes.empty()) bytes.remove_prefix(1);
  const fs::path path = Scratch() / (std::string("mesh") + extension);
  WriteBytes(path, bytes);
  sim::MeshLimits limits;
  limits.max_file_bytes = 1 << 20;
  limits.max_vertices = 100'000;
  limits.max_triangles = 100'000;
  ExpectOnlyEtaErrors([&] {
    const auto parts = sim::LoadMeshParts(path, limits);
    for (const auto& part : parts) {
      Check(part.mesh.indices.size() % 3 == 0, "mesh index count not a multiple of 3");
      for (std::uint32_t index : part.mesh.indices) {
        Check(index < part.mesh.positions.size(), "mesh index out of range");
      }
      for (const auto& p : part.mesh.positions) Check(p.allFinite(), "non-finite mesh vertex");
    }
  });
}

// --- GG-CNN weights --------------------------------------------------------------------------

// A zip archive ("PK...") goes through ReadStateDictArchive; anything else is a data.pkl pickle
// followed by "\n@@records@@\n" and its storages separated by "\n@@\n": record "data/K" is the
// K-th storage (empty when there is none).
void StateDictTarget(std::string_view bytes) {
  if (bytes.substr(0, 2) == "PK") {
    const fs::path path = Scratch() / "weights.pt";
    WriteBytes(path, bytes);
    ExpectOnlyEtaErrors([&] { ReadStateDictArchive(path); });
    return;
  }
  constexpr std::string_view kMarker = "\n@@records@@\n";
  constexpr std::string_view kSeparator = "\n@@\n";
  const size_t marker = bytes.find(kMarker);
  const std::string_view pickle = bytes.substr(0, marker);
  std::vector<std::string> records;
  if (marker != std::string_view::npos) {
    std::string_view rest = bytes.substr(marker + kMarker.size());
    while (true) {
      const size_t next = rest.find(kSeparator);
      records.emplace_back(rest.substr(0, next));
      if (next == std::string_view::npos) break;
      rest.remove_prefix(next + kSeparator.size());
    }
  }
  const auto read_record = [&](const std::string& name) -> std::string {
    const std::string key = name.substr(name.rfind('/') + 1);
    if (key.empty() || key.size() > 6 || key.find_first_not_of("0123456789") != std::string::npos)
      return {};
    const size_t index = std::stoul(key);
    return index < records.size() ? records[index] : std::string();
  };
  ExpectOnlyEtaErrors([&] {
    const StateDict state = ParseStateDictPickle(pickle, read_record, "fuzz data.pkl");
    // What was accepted writes back and reads back identically.
    for (const auto& tensor : state.tensors) {
      Check(static_cast<int64_t>(tensor.values.size()) == tensor.numel(),
            "tensor values do not match its shape");
    }
    const std::string written = SerializeStateDictPickle(state);
    const StateDict again = ParseStateDictPickle(
        written,
        [&](const std::string& name) {
          const size_t index = std::stoul(name.substr(name.rfind('/') + 1));
          const auto& values = state.tensors.at(index).values;
          return std::string(reinterpret_cast<const char*>(values.data()),
                             values.size() * sizeof(float));
        },
        "round-trip");
    Check(again.tensors.size() == state.tensors.size(), "state-dict round-trip changed the count");
    for (size_t i = 0; i < again.tensors.size(); ++i) {
      const auto& a = again.tensors[i];
      const auto& b = state.tensors[i];
      Check(a.name == b.name && a.shape == b.shape && a.values.size() == b.values.size() &&
                std::memcmp(a.values.data(), b.values.data(), a.values.size() * sizeof(float)) == 0,
            "state-dict round-trip changed a tensor");
    }
  });
}

// --- configuration ---------------------------------------------------------------------------

void LoopSettingsTarget(std::string_view bytes) {
  nlohmann::json json;
  try {
    json = nlohmann::json::parse(bytes);
  } catch (const nlohmann::json::exception&) {
    return;  // not JSON: the caller's file reader reports it (session_format::ReadJsonFile)
  }
#if ETA_FUZZ_WITH_LOOP
  ExpectOnlyEtaErrors([&] {
    const LoopSettings settings = LoopSettingsFromJson(json);
    const nlohmann::json written = ToJson(settings);
    Check(ToJson(LoopSettingsFromJson(written)) == written, "loop settings round-trip differs");
  });
#endif
  // The sections on their own, as LoopSettingsFromJson reads them (and their round trips).
  const nlohmann::json empty = nlohmann::json::object();
  const nlohmann::json& assess =
      json.is_object() && json.contains("assess") ? json["assess"] : json;
  const nlohmann::json& views =
      json.is_object() && json.contains("viewpoints") ? json["viewpoints"] : empty;
  ExpectOnlyEtaErrors([&] {
    const nlohmann::json written = ToJson(AssessSettingsFromJson(assess));
    Check(ToJson(AssessSettingsFromJson(written)) == written, "assess settings round-trip differs");
  });
  ExpectOnlyEtaErrors([&] {
    const nlohmann::json written = ToJson(ViewpointSettingsFromJson(views));
    Check(ToJson(ViewpointSettingsFromJson(written)) == written,
          "viewpoint settings round-trip differs");
  });
}

}  // namespace

const std::vector<Target>& Targets() {
  static const std::vector<Target> targets = {
      {"cornell_rectangles", CornellRectangles},
      {"jacquard_grasps", JacquardGrasps},
      {"depth_image", DepthImage},
      {"session_manifest", SessionManifest},
      {"session_step", SessionStep},
      {"session_candidates", SessionCandidates},
      {"catalogue", CatalogueTarget},
      {"mesh", Mesh},
      {"state_dict", StateDictTarget},
      {"loop_settings", LoopSettingsTarget},
  };
  return targets;
}

void Run(std::string_view target, std::string_view bytes) {
  for (const auto& candidate : Targets()) {
    if (candidate.name == target) {
      candidate.run(bytes);
      return;
    }
  }
  std::fprintf(stderr, "unknown fuzz target '%.*s'\n", static_cast<int>(target.size()),
               target.data());
  std::abort();
}

}  // namespace eta::fuzz
