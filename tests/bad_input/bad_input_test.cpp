// The bad-input table (docs/bad_inputs.md): for every parser of outside input and every kind of
// bad input, the exact ErrorKind and a message that names the file and the problem. Then the
// session guarantees: a bad step, a corrupt step file or a refused append loses nothing that was
// already recorded.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "engine/core/error.hpp"
#include "engine/core/files.hpp"
#include "engine/core/limits.hpp"
#include "engine/dataset/images.hpp"
#include "engine/dataset/rectangles.hpp"
#include "engine/gnet/network.hpp"
#include "engine/gnet/state_dict.hpp"
#include "engine/loop/exploration_loop.hpp"
#include "engine/session/cornell_export.hpp"
#include "engine/session/session.hpp"
#include "sim/assets/catalogue.hpp"
#include "sim/assets/mesh_io.hpp"

namespace eta {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;

fs::path FreshDir(const std::string& name) {
  const fs::path dir = fs::path(::testing::TempDir()) / ("eta_bad_input_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

void Put(const fs::path& path, std::string_view bytes) {
  fs::create_directories(path.parent_path());
  std::ofstream(path, std::ios::binary) << bytes;
}

std::string Png(const cv::Mat& image) {
  std::vector<uchar> bytes;
  cv::imencode(".png", image, bytes);
  return std::string(bytes.begin(), bytes.end());
}

// A PNG whose header claims width x height (16-bit grey); the pixel data never comes.
std::string PngHeader(std::uint32_t width, std::uint32_t height) {
  std::string bytes("\x89PNG\r\n\x1a\n", 8);
  bytes += std::string("\0\0\0\x0dIHDR", 8);
  for (std::uint32_t v : {width, height}) {
    for (int shift = 24; shift >= 0; shift -= 8) bytes.push_back(static_cast<char>(v >> shift));
  }
  bytes += std::string("\x10\0\0\0", 4) + std::string("\0\0\0\0", 4);  // 16 bit grey, bad CRC
  return bytes;
}

const char* kTetrahedron =
    "v 0 0 0\nv 0.05 0 0\nv 0 0.05 0\nv 0 0 0.05\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";

json CatalogueJson() {
  return {{"format_version", 1},
          {"objects",
           {{{"name", "tetra"},
             {"category", "box"},
             {"set", "target"},
             {"mesh", "m.obj"},
             {"mass", 0.1},
             {"friction", 0.7},
             {"scale", 1.0},
             {"colour", {0.5, 0.5, 0.5}}}}}};
}

StepData SmallStep(float depth_m) {
  StepData step;
  step.rgb = cv::Mat(6, 8, CV_8UC3, cv::Scalar(10, 20, 30));
  step.depth = cv::Mat(6, 8, CV_32FC1, cv::Scalar(depth_m));
  step.candidates = json::array({{{"score", depth_m}}});
  step.meta = {{"viewpoint", 0}};
  step.summary = {{"kind", "view"}};
  return step;
}

// A session with `steps` small steps, writer closed.
fs::path MakeSession(const fs::path& dir, int steps) {
  SessionWriter writer = SessionWriter::Create(dir, SessionInfo{});
  for (int i = 0; i < steps; ++i) writer.AppendStep(SmallStep(0.3f + 0.1f * i));
  return dir;
}

void WriteGnet(const fs::path& path, const StateDict& state,
               const std::map<std::string, std::string>& extra = {}) {
  WriteStateDictArchive(path, state, extra);
}

// One row of the table: make the input in `dir`, return the call that must fail.
struct BadInput {
  std::string parser;  // what reads it
  std::string kind;  // missing | empty | truncated | wrong type | NaN/Inf | huge | shape | version
  ErrorKind expected;
  std::string problem;  // a substring of the message that says what is wrong
  // Builds the input under `dir`, returns {path the message must name, the failing call}.
  std::function<std::pair<std::string, std::function<void()>>(const fs::path& dir)> make;
};

std::vector<BadInput> Table() {
  using Call = std::pair<std::string, std::function<void()>>;
  std::vector<BadInput> rows;
  auto add = [&](std::string parser, std::string kind, ErrorKind expected, std::string problem,
                 std::function<Call(const fs::path&)> make) {
    rows.push_back(
        {std::move(parser), std::move(kind), expected, std::move(problem), std::move(make)});
  };

  // Cornell rectangles (pcdNNNNcpos.txt).
  add("cornell", "missing", ErrorKind::kNotFound, "does not exist", [](const fs::path& d) {
    const fs::path p = d / "pcd0100cpos.txt";
    return Call{p.string(), [p] { ReadCornellRectangles(p); }};
  });
  add("cornell", "truncated", ErrorKind::kParse, "truncated: 3 lines", [](const fs::path& d) {
    const fs::path p = d / "pcd0100cpos.txt";
    Put(p, "1 2\n3 4\n5 6\n");
    return Call{p.string(), [p] { ReadCornellRectangles(p); }};
  });
  add("cornell", "wrong type", ErrorKind::kParse, "expected two numbers", [](const fs::path& d) {
    const fs::path p = d / "pcd0100cpos.txt";
    Put(p, "1 2\n3 four\n5 6\n7 8\n");
    return Call{p.string() + ":2", [p] { ReadCornellRectangles(p); }};
  });
  add("cornell", "NaN/Inf", ErrorKind::kParse, "infinite coordinate", [](const fs::path& d) {
    const fs::path p = d / "pcd0100cpos.txt";
    Put(p, "1 2\n3 4\ninf 6\n7 8\n");
    return Call{p.string() + ":3", [p] { ReadCornellRectangles(p); }};
  });
  add("cornell", "huge", ErrorKind::kResource, "ETA_MAX_FILE_BYTES", [](const fs::path& d) {
    const fs::path p = d / "pcd0100cpos.txt";
    Put(p, std::string(4096, '1'));
    ::setenv("ETA_MAX_FILE_BYTES", "1024", 1);
    return Call{p.string(), [p] { ReadCornellRectangles(p); }};
  });

  // Jacquard grasps (*_grasps.txt).
  add("jacquard", "empty line fields", ErrorKind::kParse,
      "expected \"x;y;theta_deg;opening;jaw_size\"", [](const fs::path& d) {
        const fs::path p = d / "a_grasps.txt";
        Put(p, "1;2;3;4\n");
        return Call{p.string() + ":1", [p] { ReadJacquardGrasps(p); }};
      });
  add("jacquard", "NaN/Inf", ErrorKind::kInvalid, "non-finite value", [](const fs::path& d) {
    const fs::path p = d / "a_grasps.txt";
    Put(p, "1;2;3;4;5\nnan;2;3;4;5\n");
    return Call{p.string() + ":2", [p] { ReadJacquardGrasps(p); }};
  });

  // Depth images (TIFF / PNG).
  add("depth image", "missing", ErrorKind::kNotFound, "does not exist", [](const fs::path& d) {
    const fs::path p = d / "pcd0100d.tiff";
    return Call{p.string(), [p] { ReadDepthImage(p); }};
  });
  add("depth image", "empty", ErrorKind::kParse, "empty file", [](const fs::path& d) {
    const fs::path p = d / "pcd0100d.tiff";
    Put(p, "");
    return Call{p.string(), [p] { ReadDepthImage(p); }};
  });
  add("depth image", "truncated", ErrorKind::kParse, "cannot decode image", [](const fs::path& d) {
    const fs::path p = d / "pcd0100d.tiff";
    WriteDepthTiff(p, cv::Mat(32, 32, CV_32FC1, cv::Scalar(0.5f)));
    const std::string bytes = ReadFile(p);
    Put(p, bytes.substr(0, bytes.size() / 3));
    return Call{p.string(), [p] { ReadDepthImage(p); }};
  });
  add("depth image", "wrong type", ErrorKind::kParse, "expected a single-channel depth image",
      [](const fs::path& d) {
        const fs::path p = d / "pcd0100d.png";
        Put(p, Png(cv::Mat(4, 4, CV_8UC3, cv::Scalar(1, 2, 3))));
        return Call{p.string(), [p] { ReadDepthImage(p); }};
      });
  add("depth image", "huge", ErrorKind::kResource, "100000x100000 pixels", [](const fs::path& d) {
    const fs::path p = d / "pcd0100d.png";
    Put(p, PngHeader(100000, 100000));
    return Call{p.string(), [p] { ReadDepthImage(p); }};
  });
  add("colour image", "wrong type", ErrorKind::kParse, "expected an 8-bit", [](const fs::path& d) {
    const fs::path p = d / "pcd0100r.tiff";
    WriteDepthTiff(p, cv::Mat(4, 4, CV_32FC1, cv::Scalar(0.5f)));
    return Call{p.string(), [p] { ReadRgbImage(p); }};
  });

  // Session manifest.
  add("session", "missing", ErrorKind::kNotFound, "no session manifest", [](const fs::path& d) {
    return Call{(d / "manifest.json").string(), [d] { SessionReader::Open(d); }};
  });
  add("session", "empty", ErrorKind::kParse, "empty file, expected JSON", [](const fs::path& d) {
    MakeSession(d / "s", 1);
    Put(d / "s" / "manifest.json", "");
    return Call{(d / "s" / "manifest.json").string(), [d] { SessionReader::Open(d / "s"); }};
  });
  add("session", "truncated", ErrorKind::kParse, "not valid JSON (truncated or corrupt)",
      [](const fs::path& d) {
        MakeSession(d / "s", 1);
        const fs::path p = d / "s" / "manifest.json";
        const std::string bytes = ReadFile(p);
        Put(p, bytes.substr(0, bytes.size() / 2));
        return Call{p.string(), [d] { SessionReader::Open(d / "s"); }};
      });
  add("session", "wrong type", ErrorKind::kParse, "field \"seed\" must be a non-negative integer",
      [](const fs::path& d) {
        MakeSession(d / "s", 1);
        const fs::path p = d / "s" / "manifest.json";
        json manifest = json::parse(ReadFile(p));
        manifest["seed"] = "seven";
        Put(p, manifest.dump());
        return Call{p.string(), [d] { SessionReader::Open(d / "s"); }};
      });
  add("session", "version", ErrorKind::kUnsupported, "session format 2 is newer",
      [](const fs::path& d) {
        MakeSession(d / "s", 1);
        const fs::path p = d / "s" / "manifest.json";
        json manifest = json::parse(ReadFile(p));
        manifest["format_version"] = 2;
        Put(p, manifest.dump());
        return Call{p.string(), [d] { SessionReader::Open(d / "s"); }};
      });
  add("session", "NaN/Inf", ErrorKind::kParse, "number overflow", [](const fs::path& d) {
    MakeSession(d / "s", 1);
    const fs::path p = d / "s" / "manifest.json";
    std::string text = ReadFile(p);
    text.replace(text.find("\"seed\": 0"), 9, "\"seed\": 1e999");  // JSON has no inf
    Put(p, text);
    return Call{p.string(), [d] { SessionReader::Open(d / "s"); }};
  });
  add("catalogue", "NaN/Inf", ErrorKind::kParse, "number overflow", [](const fs::path& d) {
    Put(d / "m.obj", kTetrahedron);
    std::string text = CatalogueJson().dump();
    text.replace(text.find("0.1"), 3, "1e999");
    Put(d / "catalogue.json", text);
    const fs::path p = d / "catalogue.json";
    return Call{p.string(), [p] { sim::ObjectCatalogue::Load(p); }};
  });
  add("session votes", "version", ErrorKind::kUnsupported, "session format 3 is newer",
      [](const fs::path& d) {
        MakeSession(d / "s", 1);
        const fs::path p = d / "s" / "annotations" / "votes.json";
        Put(p, R"({"format_version": 3, "steps": {}})");
        return Call{p.string(), [d] { SessionReader::Open(d / "s").LoadVotes(0); }};
      });
  add("session step", "huge", ErrorKind::kResource, "100000x100000 pixels", [](const fs::path& d) {
    MakeSession(d / "s", 2);
    const fs::path p = d / "s" / "steps" / "0001" / "step.json";
    json step = json::parse(ReadFile(p));
    step["width"] = 100000;
    step["height"] = 100000;
    Put(p, step.dump());
    return Call{p.string(), [d] { SessionReader::Open(d / "s").LoadStep(1); }};
  });
  add("session step", "wrong type", ErrorKind::kParse, "field \"files\" must be an object",
      [](const fs::path& d) {
        MakeSession(d / "s", 2);
        const fs::path p = d / "s" / "steps" / "0001" / "step.json";
        json step = json::parse(ReadFile(p));
        step["files"] = "rgb.png";
        Put(p, step.dump());
        return Call{p.string(), [d] { SessionReader::Open(d / "s").LoadStep(1); }};
      });
  add("session candidates", "truncated", ErrorKind::kParse, "not valid JSON",
      [](const fs::path& d) {
        MakeSession(d / "s", 2);
        const fs::path p = d / "s" / "steps" / "0001" / "candidates.json";
        Put(p, "[{\"score\": 4");
        return Call{p.string(), [d] { SessionReader::Open(d / "s").LoadStep(1); }};
      });
  add("session depth", "truncated", ErrorKind::kParse, "cannot decode image",
      [](const fs::path& d) {
        MakeSession(d / "s", 2);
        const fs::path p = d / "s" / "steps" / "0001" / "depth.tiff";
        const std::string bytes = ReadFile(p);
        Put(p, bytes.substr(0, bytes.size() / 4));
        return Call{p.string(), [d] { SessionReader::Open(d / "s").LoadStep(1); }};
      });

  // Object catalogue.
  add("catalogue", "missing", ErrorKind::kNotFound, "does not exist", [](const fs::path& d) {
    const fs::path p = d / "catalogue.json";
    return Call{p.string(), [p] { sim::ObjectCatalogue::Load(p); }};
  });
  add("catalogue", "empty", ErrorKind::kParse, "not valid JSON", [](const fs::path& d) {
    const fs::path p = d / "catalogue.json";
    Put(p, "");
    return Call{p.string(), [p] { sim::ObjectCatalogue::Load(p); }};
  });
  add("catalogue", "wrong type", ErrorKind::kParse, "'mass'", [](const fs::path& d) {
    Put(d / "m.obj", kTetrahedron);
    json c = CatalogueJson();
    c["objects"][0]["mass"] = "heavy";
    Put(d / "catalogue.json", c.dump());
    const fs::path p = d / "catalogue.json";
    return Call{p.string() + ": objects[0] ('tetra')", [p] { sim::ObjectCatalogue::Load(p); }};
  });
  add("catalogue", "NaN/Inf", ErrorKind::kInvalid, "mass", [](const fs::path& d) {
    Put(d / "m.obj", kTetrahedron);
    json c = CatalogueJson();
    c["objects"][0]["mass"] = -1.0;
    Put(d / "catalogue.json", c.dump());
    const fs::path p = d / "catalogue.json";
    return Call{p.string() + ": objects[0] ('tetra')", [p] { sim::ObjectCatalogue::Load(p); }};
  });
  add("catalogue", "version", ErrorKind::kUnsupported, "format_version 2 is newer",
      [](const fs::path& d) {
        Put(d / "m.obj", kTetrahedron);
        json c = CatalogueJson();
        c["format_version"] = 2;
        Put(d / "catalogue.json", c.dump());
        const fs::path p = d / "catalogue.json";
        return Call{p.string(), [p] { sim::ObjectCatalogue::Load(p); }};
      });
  add("catalogue", "missing mesh", ErrorKind::kNotFound, "m.obj' does not exist",
      [](const fs::path& d) {
        Put(d / "catalogue.json", CatalogueJson().dump());
        const fs::path p = d / "catalogue.json";
        return Call{p.string(), [p] { sim::ObjectCatalogue::Load(p); }};
      });

  // Meshes.
  add("mesh", "missing", ErrorKind::kNotFound, "mesh file does not exist", [](const fs::path& d) {
    const fs::path p = d / "m.obj";
    return Call{p.string(), [p] { sim::LoadMesh(p); }};
  });
  add("mesh", "empty", ErrorKind::kInvalid, "mesh file is empty", [](const fs::path& d) {
    const fs::path p = d / "m.obj";
    Put(p, "");
    return Call{p.string(), [p] { sim::LoadMesh(p); }};
  });
  add("mesh", "truncated", ErrorKind::kParse, "line 4: vertex needs 3..7 numbers, found 2",
      [](const fs::path& d) {
        const fs::path p = d / "m.obj";
        Put(p, "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0\n");
        return Call{p.string(), [p] { sim::LoadMesh(p); }};
      });
  add("mesh", "NaN/Inf", ErrorKind::kInvalid, "non-finite number", [](const fs::path& d) {
    const fs::path p = d / "m.obj";
    Put(p, "v 0 0 0\nv 1 0 0\nv nan 1 0\nf 1 2 3\n");
    return Call{p.string(), [p] { sim::LoadMesh(p); }};
  });
  add("mesh", "huge", ErrorKind::kResource, "4 triangles, more than the limit of 2",
      [](const fs::path& d) {
        const fs::path p = d / "m.obj";
        Put(p, kTetrahedron);
        return Call{p.string(), [p] {
                      sim::MeshLimits limits;
                      limits.max_triangles = 2;
                      sim::LoadMesh(p, limits);
                    }};
      });
  // A folder of meshes: a bad file is skipped, so these are the cases that are still errors.
  add("mesh folder", "truncated (the object asked for)", ErrorKind::kParse,
      "line 4: vertex needs 3..7 numbers, found 2", [](const fs::path& d) {
        Put(d / "good.obj", kTetrahedron);
        const fs::path p = d / "cut.obj";
        Put(p, "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0\n");
        return Call{p.string(), [d] { sim::ObjectCatalogue::FromMeshFolder(d).Find("cut"); }};
      });
  add("mesh folder", "every file unreadable", ErrorKind::kParse,
      "none of the 2 mesh files could be loaded", [](const fs::path& d) {
        Put(d / "a.obj", "v 0 0 0\nf 1 2 3\n");
        Put(d / "b.obj", "");
        return Call{(d / "a.obj").string(), [d] { sim::ObjectCatalogue::FromMeshFolder(d); }};
      });
  add("session export-cornell", "every step damaged", ErrorKind::kParse, "nothing exported",
      [](const fs::path& d) {
        MakeSession(d / "s", 2);
        for (const char* step : {"0000", "0001"}) {
          const fs::path file = d / "s" / "steps" / step / "step.json";
          Put(file, ReadFile(file).substr(0, 40));
        }
        return Call{(d / "s" / "steps" / "0001" / "step.json").string(),
                    [d] { ExportCornell(SessionReader::Open(d / "s"), d / "out"); }};
      });

  // GG-CNN weights (state dicts, checkpoints).
  add("weights", "missing", ErrorKind::kNotFound, "does not exist", [](const fs::path& d) {
    const fs::path p = d / "w.pt";
    return Call{p.string(), [p] { GraspNetwork::Load(p); }};
  });
  add("weights", "empty", ErrorKind::kParse, "not a zip archive", [](const fs::path& d) {
    const fs::path p = d / "w.pt";
    Put(p, "");
    return Call{p.string(), [p] { GraspNetwork::Load(p); }};
  });
  add("weights", "truncated", ErrorKind::kParse, "corrupt or truncated archive",
      [](const fs::path& d) {
        const fs::path p = d / "w.pt";
        GraspNetwork::Create(GnetArchitecture::kGgcnn, 1, 1).Save(p);
        const std::string bytes = ReadFile(p);
        Put(p, bytes.substr(0, bytes.size() / 2));
        return Call{p.string(), [p] { GraspNetwork::Load(p); }};
      });
  add("weights", "wrong type", ErrorKind::kInvalid, "not a GG-CNN / GG-CNN2 state dict",
      [](const fs::path& d) {
        const fs::path p = d / "w.pt";
        StateDict state;
        state.tensors.push_back({"fc.weight", {2, 2}, {1, 2, 3, 4}});
        WriteGnet(p, state);
        return Call{p.string(), [p] { GraspNetwork::Load(p); }};
      });
  add("weights", "NaN/Inf", ErrorKind::kInvalid, "holds NaN/inf", [](const fs::path& d) {
    const fs::path p = d / "w.pt";
    GraspNetwork::Create(GnetArchitecture::kGgcnn, 1, 1).Save(p);
    StateDictArchive archive = ReadStateDictArchive(p);
    archive.state.tensors.back().values[0] = std::numeric_limits<float>::infinity();
    WriteGnet(p, archive.state, archive.extra_records);
    return Call{p.string() + ": '" + archive.state.tensors.back().name + "'",
                [p] { GraspNetwork::Load(p); }};
  });
  add("weights", "shape", ErrorKind::kInvalid, "expected [", [](const fs::path& d) {
    const fs::path p = d / "w.pt";
    GraspNetwork::Create(GnetArchitecture::kGgcnn, 1, 1).Save(p);
    StateDictArchive archive = ReadStateDictArchive(p);
    NamedTensor* bias = nullptr;
    for (auto& t : archive.state.tensors) {
      if (t.shape.size() == 1) bias = &t;
    }
    bias->shape = {bias->shape[0] + 1};
    bias->values.push_back(0.0f);
    WriteGnet(p, archive.state, archive.extra_records);
    return Call{p.string() + ": '" + bias->name + "'", [p] { GraspNetwork::Load(p); }};
  });
  add("weights", "version", ErrorKind::kUnsupported, "checkpoint version 2 is newer",
      [](const fs::path& d) {
        const fs::path p = d / "w.pt";
        GraspNetwork::Create(GnetArchitecture::kGgcnn, 1, 1).Save(p);
        StateDictArchive archive = ReadStateDictArchive(p);
        json metadata = json::parse(archive.extra_records.at("eta_metadata.json"));
        metadata["version"] = 2;
        archive.extra_records["eta_metadata.json"] = metadata.dump();
        WriteGnet(p, archive.state, archive.extra_records);
        return Call{p.string() + ": eta_metadata.json", [p] { GraspNetwork::Load(p); }};
      });
  add("weights", "legacy format", ErrorKind::kUnsupported, "legacy (pre-1.6, non-zip)",
      [](const fs::path& d) {
        const fs::path p = d / "w.pt";
        Put(p, std::string("\x80\x02\x8a\x0a", 4) + "legacy torch.save");
        return Call{p.string(), [p] { GraspNetwork::Load(p); }};
      });

  // Loop settings (JSON objects from a settings file or a session manifest).
  add("loop settings", "wrong type", ErrorKind::kParse, "loop settings", [](const fs::path&) {
    return Call{"loop settings",
                [] { LoopSettingsFromJson(json::parse(R"({"candidates_per_view": "ten"})")); }};
  });
  add("loop settings", "NaN/Inf", ErrorKind::kInvalid, "assess.quality.epsilon",
      [](const fs::path&) {
        return Call{"assess.quality.epsilon", [] {
                      json j = {{"assess", {{"quality", {{"epsilon", INFINITY}}}}}};
                      LoopSettingsFromJson(j);
                    }};
      });
  add("loop settings", "huge", ErrorKind::kInvalid, "candidates_per_view", [](const fs::path&) {
    return Call{"loop settings", [] {
                  LoopSettingsFromJson(json{{"candidates_per_view", 1000000}});
                }};
  });
  return rows;
}

// One test walks the whole table (one process: the binary links libtorch, whose start-up would
// otherwise be paid per row); each row's failure names the row.
TEST(BadInputTable, ExactKindAndAMessageNamingTheFileAndTheProblem) {
  const std::vector<BadInput> table = Table();
  for (size_t i = 0; i < table.size(); ++i) {
    const BadInput& row = table[i];
    SCOPED_TRACE("row " + std::to_string(i) + ": " + row.parser + " / " + row.kind);
    const fs::path dir = FreshDir(std::to_string(i));
    const auto [names, call] = row.make(dir);
    try {
      call();
      ADD_FAILURE() << "accepted bad input";
    } catch (const Error& e) {
      EXPECT_EQ(ToString(e.kind()), ToString(row.expected)) << e.what();
      const std::string message = e.what();
      EXPECT_NE(message.find(names), std::string::npos)
          << "message does not name \"" << names << "\": " << message;
      EXPECT_NE(message.find(row.problem), std::string::npos)
          << "message does not say \"" << row.problem << "\": " << message;
    }
    ::unsetenv("ETA_MAX_FILE_BYTES");
    fs::remove_all(dir);
  }
}

// --- accepted, with one warning line that names the file ----------------------------------------

// A row of the second table (docs/bad_inputs.md, "Accepted with a warning"): the input loads, and
// exactly one of the warnings names the file and says the problem.
struct WarnedInput {
  std::string parser;
  std::string kind;
  std::string problem;  // a substring of the warning
  // Builds the input under `dir`; returns {file the warning must name, the call, which returns
  // every warning line it produced}.
  std::function<std::pair<std::string, std::function<std::vector<std::string>()>>(
      const fs::path& dir)>
      make;
};

std::vector<std::string> MeshWarnings(const fs::path& path) {
  return sim::LoadMeshFile(path).warnings;
}

std::vector<std::string> FolderWarnings(const fs::path& dir) {
  const sim::MeshFolderScan scan = sim::ScanMeshFolder(dir);
  std::vector<std::string> lines = scan.warnings;
  for (const auto& skipped : scan.skipped) lines.push_back("skipped " + skipped.message);
  EXPECT_FALSE(scan.loaded.empty());
  return lines;
}

// A tetrahedron with one normal per face, the second written as `bad_normal`.
std::string TetrahedronWithNormal(const std::string& bad_normal) {
  return std::string(kTetrahedron).substr(0, std::string(kTetrahedron).find("f ")) +
         "vn 0 0 -1\nvn " + bad_normal + "\nvn -1 0 0\nvn 1 1 1\n" +
         "f 1//1 3//1 2//1\nf 1//2 2//2 4//2\nf 1//3 4//3 3//3\nf 2//4 3//4 4//4\n";
}

std::vector<WarnedInput> WarningTable() {
  using Call = std::pair<std::string, std::function<std::vector<std::string>()>>;
  std::vector<WarnedInput> rows;
  auto add = [&](std::string parser, std::string kind, std::string problem,
                 std::function<Call(const fs::path&)> make) {
    rows.push_back({std::move(parser), std::move(kind), std::move(problem), std::move(make)});
  };
  add("mesh (OBJ)", "`vn nan nan nan`",
      "1 vertex normal is non-finite or zero (from 1 `vn` line, the first on line 6)",
      [](const fs::path& d) {
        const fs::path p = d / "m.obj";
        Put(p, TetrahedronWithNormal("nan nan nan"));
        return Call{p.string(), [p] { return MeshWarnings(p); }};
      });
  add("mesh (OBJ)", "`vn 0 0 0`", "replaced by normals recomputed from the faces",
      [](const fs::path& d) {
        const fs::path p = d / "m.obj";
        Put(p, TetrahedronWithNormal("0 0 0"));
        return Call{p.string(), [p] { return MeshWarnings(p); }};
      });
  add("mesh (OBJ)", "mtllib missing",
      "line 1: material library 'material.mtl' does not exist beside it", [](const fs::path& d) {
        const fs::path p = d / "m.obj";
        Put(p, std::string("mtllib material.mtl\n") + kTetrahedron);
        return Call{p.string(), [p] { return MeshWarnings(p); }};
      });
  // Textured OBJ: map_Kd applies to faces with texture coordinates.
  const std::string textured =
      std::string("mtllib m.mtl\nusemtl skin\n") +
      std::string(kTetrahedron).substr(0, std::string(kTetrahedron).find("f ")) +
      "vt 0 0\nvt 1 0\nvt 0 1\nvt 1 1\n"
      "f 1/1 3/3 2/2\nf 1/1 2/2 4/4\nf 1/1 4/4 3/3\nf 2/2 3/3 4/4\n";
  add("mesh (OBJ + MTL)", "map_Kd missing", "texture 'skin.png' does not exist",
      [textured](const fs::path& d) {
        Put(d / "m.obj", textured);
        Put(d / "m.mtl", "newmtl skin\nmap_Kd skin.png\n");
        const fs::path p = d / "m.obj";
        return Call{p.string(), [p] { return MeshWarnings(p); }};
      });
  add("mesh (OBJ + MTL)", "texture truncated", "cannot decode image",
      [textured](const fs::path& d) {
        Put(d / "m.obj", textured);
        Put(d / "m.mtl", "newmtl skin\nmap_Kd skin.png\n");
        const std::string png = Png(cv::Mat(16, 16, CV_8UC3, cv::Scalar(1, 2, 3)));
        Put(d / "skin.png", png.substr(0, png.size() / 2));
        const fs::path p = d / "m.obj";
        return Call{(d / "skin.png").string(), [p] { return MeshWarnings(p); }};
      });
  add("mesh (OBJ + MTL)", "texture header 100000x100000", "100000x100000 pixels",
      [textured](const fs::path& d) {
        Put(d / "m.obj", textured);
        Put(d / "m.mtl", "newmtl skin\nmap_Kd skin.png\n");
        Put(d / "skin.png", PngHeader(100000, 100000));
        const fs::path p = d / "m.obj";
        return Call{(d / "skin.png").string(), [p] { return MeshWarnings(p); }};
      });
  add("mesh folder", "truncated neighbour", "skipped", [](const fs::path& d) {
    Put(d / "good.obj", kTetrahedron);
    Put(d / "cut.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n");
    return Call{(d / "cut.obj").string() + ": line 4: face needs at least 3 vertices",
                [d] { return FolderWarnings(d); }};
  });
  add("mesh folder", "millimetre STL", "if the file is in millimetres, pass --mesh-scale 0.001",
      [](const fs::path& d) {
        Put(d / "part.stl", std::string("solid p\n") +
                                "facet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 80 0 0\n"
                                "vertex 0 50 0\nendloop\nendfacet\nendsolid p\n");
        return Call{(d / "part.stl").string(), [d] { return FolderWarnings(d); }};
      });
  add("session export-cornell", "one step.json truncated", "not valid JSON", [](const fs::path& d) {
    MakeSession(d / "s", 3);
    const fs::path file = d / "s" / "steps" / "0001" / "step.json";
    Put(file, ReadFile(file).substr(0, 40));
    return Call{file.string(), [d] {
                  const CornellExportReport report =
                      ExportCornell(SessionReader::Open(d / "s"), d / "out");
                  EXPECT_EQ(report.samples.size(), 2u);
                  std::vector<std::string> lines;
                  for (const auto& damaged : report.damaged) lines.push_back(damaged.error);
                  return lines;
                }};
  });
  return rows;
}

TEST(BadInputWarnings, AcceptedWithOneWarningLineNamingTheFile) {
  const std::vector<WarnedInput> table = WarningTable();
  for (size_t i = 0; i < table.size(); ++i) {
    const WarnedInput& row = table[i];
    SCOPED_TRACE("row " + std::to_string(i) + ": " + row.parser + " / " + row.kind);
    const fs::path dir = FreshDir("warn_" + std::to_string(i));
    const auto [names, call] = row.make(dir);
    std::vector<std::string> warnings;
    try {
      warnings = call();
    } catch (const Error& e) {
      ADD_FAILURE() << "refused an input that should load with a warning: " << e.what();
      continue;
    }
    size_t matching = 0;
    std::string all;
    for (const auto& line : warnings) {
      all += line + "\n";
      EXPECT_EQ(line.find('\n'), std::string::npos) << "a warning is one line: " << line;
      if (line.find(names) != std::string::npos && line.find(row.problem) != std::string::npos) {
        ++matching;
      }
    }
    EXPECT_EQ(matching, 1u) << "expected one warning naming \"" << names << "\" and saying \""
                            << row.problem << "\"; got:\n"
                            << all;
    fs::remove_all(dir);
  }
}

// --- nothing in an open session is lost -------------------------------------------------------

TEST(BadInputSession, RefusedAppendLeavesEarlierStepsAndTheWriterUsable) {
  const fs::path dir = FreshDir("refused_append");
  SessionWriter writer = SessionWriter::Create(dir / "s", SessionInfo{});
  writer.AppendStep(SmallStep(0.3f));
  writer.AppendStep(SmallStep(0.4f));
  StepData bad = SmallStep(0.5f);
  bad.depth = cv::Mat(3, 3, CV_32FC1, cv::Scalar(0.5f));  // wrong size
  try {
    writer.AppendStep(bad);
    FAIL() << "accepted a step whose depth is not the size of its rgb";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kInvalid);
    EXPECT_NE(std::string(e.what()).find("StepData.depth"), std::string::npos) << e.what();
  }
  bad = SmallStep(0.5f);
  bad.rgb = cv::Mat(6, 8, CV_32FC3, cv::Scalar(0.1, 0.2, 0.3));  // wrong type
  EXPECT_THROW(writer.AppendStep(bad), Error);
  bad = SmallStep(0.5f);
  bad.meta = json::array({1, 2});  // wrong JSON type
  EXPECT_THROW(writer.AppendStep(bad), Error);
  bad = SmallStep(0.5f);
  bad.candidates = json::array({std::string("\xff\xfe")});  // not UTF-8
  EXPECT_THROW(writer.AppendStep(bad), Error);

  // Both earlier steps are intact, from a reader opened now, and the writer still appends.
  {
    const SessionReader reader = SessionReader::Open(dir / "s");
    ASSERT_EQ(reader.steps().size(), 2u);
    EXPECT_FLOAT_EQ(reader.LoadStep(0).depth.at<float>(0, 0), 0.3f);
    EXPECT_FLOAT_EQ(reader.LoadStep(1).depth.at<float>(0, 0), 0.4f);
    EXPECT_TRUE(reader.ignored().empty()) << reader.ignored().front().path;
  }
  EXPECT_EQ(writer.AppendStep(SmallStep(0.6f)), 2);
  const SessionReader reader = SessionReader::Open(dir / "s");
  ASSERT_EQ(reader.steps().size(), 3u);
  EXPECT_FLOAT_EQ(reader.LoadStep(2).depth.at<float>(0, 0), 0.6f);
}

TEST(BadInputSession, CorruptStepFilesAffectOnlyThatStep) {
  const fs::path dir = FreshDir("corrupt_step");
  MakeSession(dir / "s", 3);
  const fs::path step1 = dir / "s" / "steps" / "0001";
  Put(step1 / "rgb.png", "not a png");
  Put(step1 / "candidates.json", "");
  Put(dir / "s" / "steps" / "0002" / "step.json", "{\"index\": 2");
  const SessionReader reader = SessionReader::Open(dir / "s");
  ASSERT_EQ(reader.steps().size(), 3u);
  EXPECT_FLOAT_EQ(reader.LoadStep(0).depth.at<float>(0, 0), 0.3f);
  try {
    reader.LoadStep(1);
    FAIL() << "loaded a step with a corrupt rgb.png";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kParse);
    EXPECT_NE(std::string(e.what()).find((step1 / "rgb.png").string()), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(reader.LoadStep(2), Error);
  // Resuming keeps every step the manifest lists and appends after them.
  SessionWriter writer = SessionWriter::Resume(dir / "s");
  EXPECT_EQ(writer.AppendStep(SmallStep(0.9f)), 3);
  EXPECT_FLOAT_EQ(SessionReader::Open(dir / "s").LoadStep(0).depth.at<float>(0, 0), 0.3f);
}

TEST(BadInputSession, HugeImageInAStepIsRefusedBeforeDecoding) {
  const fs::path dir = FreshDir("huge_step_image");
  MakeSession(dir / "s", 2);
  const fs::path mask_free_rgb = dir / "s" / "steps" / "0001" / "rgb.png";
  Put(mask_free_rgb, PngHeader(60000, 60000));
  const SessionReader reader = SessionReader::Open(dir / "s");
  try {
    reader.LoadStep(1);
    FAIL() << "decoded a 60000x60000 image";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kResource) << e.what();
    EXPECT_NE(std::string(e.what()).find(mask_free_rgb.string()), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW(reader.LoadStep(0));
}

TEST(InputLimits, EnvironmentOverridesAndMalformedValues) {
  ::setenv("ETA_MAX_IMAGE_PIXELS", "100", 1);
  EXPECT_EQ(CurrentInputLimits().max_image_pixels, 100u);
  EXPECT_THROW(CheckImagePixels(11, 10, "x.png", CurrentInputLimits()), Error);
  EXPECT_NO_THROW(CheckImagePixels(10, 10, "x.png", CurrentInputLimits()));
  ::setenv("ETA_MAX_IMAGE_PIXELS", "lots", 1);
  try {
    CurrentInputLimits();
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kInvalid);
    EXPECT_NE(std::string(e.what()).find("ETA_MAX_IMAGE_PIXELS"), std::string::npos);
  }
  ::unsetenv("ETA_MAX_IMAGE_PIXELS");
  // Overflow-safe: 2^32 x 2^32 does not wrap around to a small product.
  EXPECT_THROW(CheckImagePixels(1ull << 32, 1ull << 32, "x.png", InputLimits{}), Error);
  EXPECT_THROW(CheckPoolEntries(InputLimits{}.max_pool_entries + 1, "pool", InputLimits{}), Error);
  const auto size = PeekImageDimensions(PngHeader(640, 480));
  ASSERT_TRUE(size.has_value());
  EXPECT_EQ(size->width, 640u);
  EXPECT_EQ(size->height, 480u);
}

}  // namespace
}  // namespace eta
