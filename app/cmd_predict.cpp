// `eta predict`: GNet grasps for one depth image, as GG-CNN's pipeline gives them.
#include <chrono>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "app/commands.hpp"
#include "engine/core/error.hpp"
#include "engine/dataset/images.hpp"
#include "engine/gnet/detector.hpp"

namespace eta::app {
namespace {

cv::Point ParseCropOrigin(const std::string& text) {
  const size_t comma = text.find(',');
  try {
    if (comma != std::string::npos) {
      size_t end_x = 0, end_y = 0;
      const int x = std::stoi(text.substr(0, comma), &end_x);
      const std::string y_text = text.substr(comma + 1);
      const int y = std::stoi(y_text, &end_y);
      if (end_x == comma && end_y == y_text.size()) return {x, y};
    }
  } catch (const std::exception&) {
  }
  Fail(ErrorKind::kInvalid, "--crop-origin",
       "expected X,Y (integers, column,row), got '" + text + "'");
}

}  // namespace

int RunPredict(Args& args) {
  const std::string weights = args.Require("--weights");
  const std::string depth_path = args.Require("--depth");
  const std::optional<std::string> rgb_path = args.Value("--rgb");
  const std::optional<std::string> origin_text = args.Value("--crop-origin");
  const int top = args.Int("--top", 1);
  const bool json = args.Flag("--json");
  args.Finish();
  if (top < 1) Fail(ErrorKind::kInvalid, "--top", "must be >= 1");

  GraspDetector detector = GraspDetector::Load(weights);
  const cv::Mat depth = ReadDepthImage(depth_path);
  cv::Mat rgb;
  if (rgb_path) rgb = ReadRgbImage(*rgb_path);
  if (detector.network().info().input_channels == 4 && rgb.empty()) {
    Fail(ErrorKind::kInvalid, weights, "this network takes RGB-D input: pass --rgb");
  }
  const std::optional<cv::Point> origin =
      origin_text ? std::optional<cv::Point>(ParseCropOrigin(*origin_text)) : std::nullopt;
  const auto start = std::chrono::steady_clock::now();
  const Detection detection = detector.Detect(depth, origin, rgb, top);
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();

  if (json) {
    nlohmann::json grasps = nlohmann::json::array();
    for (const ImageGrasp& g : detection.grasps) {
      grasps.push_back({{"row", g.y},
                        {"col", g.x},
                        {"angle", g.angle},
                        {"length", g.width},
                        {"width", g.JawSize()},
                        {"quality", g.quality}});
    }
    const nlohmann::json out = {
        {"weights", weights},
        {"architecture", ToString(detector.network().info().architecture)},
        {"input_channels", detector.network().info().input_channels},
        {"depth", depth_path},
        {"crop_origin", {detection.crop_origin.x, detection.crop_origin.y}},
        {"predict_ms", ms},
        {"grasps", grasps},
    };
    std::printf("%s\n", out.dump(2).c_str());
    return 0;
  }
  std::printf("%s on %s, crop origin (%d, %d), %.1f ms\n",
              ToString(detector.network().info().architecture), depth_path.c_str(),
              detection.crop_origin.x, detection.crop_origin.y, ms);
  if (detection.grasps.empty()) std::printf("no grasp above the quality threshold\n");
  for (size_t i = 0; i < detection.grasps.size(); ++i) {
    const ImageGrasp& g = detection.grasps[i];
    std::printf(
        "#%zu  row %4.0f  col %4.0f  angle %+.4f rad  length %6.2f px  width %6.2f px  "
        "quality %.4f\n",
        i + 1, g.y, g.x, g.angle, g.width, g.JawSize(), g.quality);
  }
  return 0;
}

}  // namespace eta::app
