// Writes the binary seed inputs of tests/fuzz/*/corpus (images, sessions, weights, settings) from
// the project's own writers, so the seeds are in exactly the format the workbench produces:
//   build/tests/fuzz/eta_fuzz_make_seeds tests/fuzz
// The text seeds (grasp files, catalogues, meshes) are written by hand and committed as they are.
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "engine/core/error.hpp"
#include "engine/core/files.hpp"
#include "engine/dataset/images.hpp"
#include "engine/gnet/state_dict.hpp"
#include "engine/loop/exploration_loop.hpp"
#include "engine/session/session.hpp"

namespace fs = std::filesystem;
using namespace eta;

namespace {

void Put(const fs::path& path, const std::string& bytes) {
  fs::create_directories(path.parent_path());
  std::ofstream(path, std::ios::binary) << bytes;
  std::printf("%s (%zu bytes)\n", path.c_str(), bytes.size());
}

std::string Encode(const char* extension, const cv::Mat& image) {
  std::vector<uchar> bytes;
  cv::imencode(extension, image, bytes);
  return std::string(bytes.begin(), bytes.end());
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: eta_fuzz_make_seeds tests/fuzz\n");
    return 2;
  }
  const fs::path root = argv[1];
  try {
    // Depth and colour images, small so the fuzzer runs fast.
    cv::Mat depth(6, 8, CV_32FC1);
    for (int r = 0; r < depth.rows; ++r)
      for (int c = 0; c < depth.cols; ++c) depth.at<float>(r, c) = 0.3f + 0.01f * (r * 8 + c);
    depth.at<float>(0, 0) = std::numeric_limits<float>::quiet_NaN();
    const fs::path scratch = fs::temp_directory_path() / "eta-fuzz-seeds";
    fs::remove_all(scratch);
    WriteDepthTiff(scratch / "d.tiff", depth);
    Put(root / "depth_image/corpus/float32.tiff", ReadFile(scratch / "d.tiff"));
    cv::Mat millimetres;
    depth.convertTo(millimetres, CV_16U, 1000.0);
    Put(root / "depth_image/corpus/uint16.png", Encode(".png", millimetres));
    Put(root / "depth_image/corpus/rgb.png",
        Encode(".png", cv::Mat(6, 8, CV_8UC3, cv::Scalar(1, 2, 3))));
    Put(root / "depth_image/corpus/rgba.png",
        Encode(".png", cv::Mat(4, 4, CV_8UC4, cv::Scalar(9))));

    // A session: manifest, step.json, candidates.json.
    SessionInfo info;
    info.settings = ToJson(LoopSettings{});
    info.seed = 3;
    info.name = "seed";
    SessionWriter writer = SessionWriter::Create(scratch / "session", info);
    StepData step;
    step.rgb = cv::Mat(6, 8, CV_8UC3, cv::Scalar(10, 20, 30));
    step.depth = depth;
    step.mask = cv::Mat(6, 8, CV_8UC1, cv::Scalar(255));
    step.candidates = nlohmann::json::array(
        {{{"x", 3.5}, {"y", 2}, {"angle", 0.3}, {"width", 12}, {"score", 4.5}, {"pass", true}}});
    step.meta = {{"viewpoint", 1}, {"kind", "view"}};
    step.summary = {{"kind", "view"}, {"viewpoint", 1}};
    writer.AppendStep(step);
    writer.AppendStep(step);
    const fs::path session = scratch / "session";
    Put(root / "session_manifest/corpus/manifest.json", ReadFile(session / "manifest.json"));
    Put(root / "session_step/corpus/step.json", ReadFile(session / "steps/0001/step.json"));
    Put(root / "session_candidates/corpus/candidates.json",
        ReadFile(session / "steps/0000/candidates.json"));

    // GG-CNN weights: a two-tensor state dict as a bare pickle (+ storage bytes) and as a zip.
    StateDict state;
    state.tensors.push_back({"conv1.weight", {2, 1, 2, 2}, std::vector<float>(8, 0.5f)});
    state.tensors.push_back({"conv1.bias", {2}, {0.25f, -1.0f}});
    std::string pickle = SerializeStateDictPickle(state) + "\n@@records@@\n";
    for (size_t i = 0; i < state.tensors.size(); ++i) {
      const auto& values = state.tensors[i].values;
      if (i > 0) pickle += "\n@@\n";
      pickle.append(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(float));
    }
    Put(root / "state_dict/corpus/pickle.bin", pickle);
    WriteStateDictArchive(scratch / "w.pt", state, {{"eta_metadata.json", "{\"epoch\": 1}"}});
    Put(root / "state_dict/corpus/archive.pt", ReadFile(scratch / "w.pt"));

    // Loop settings with every key.
    Put(root / "loop_settings/corpus/defaults.json", ToJson(LoopSettings{}).dump(2) + "\n");
    fs::remove_all(scratch);
  } catch (const Error& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
  return 0;
}
