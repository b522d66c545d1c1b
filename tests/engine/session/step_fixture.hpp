#pragma once
// Deterministic step contents for the session tests: the same (seed, index, size) always gives the
// same images and JSON, so a test (or the crash-test child) can regenerate what was written.
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "engine/session/session.hpp"

namespace eta::testing {

inline StepData MakeStep(std::uint64_t seed, int index, int width = 640, int height = 480) {
  cv::RNG rng(seed * 1000003ULL + static_cast<std::uint64_t>(index) * 7919ULL + 1);
  StepData step;
  // A smooth scene with a little sensor noise: compresses like a camera image, not like noise.
  cv::Mat coarse(std::max(2, height / 32), std::max(2, width / 32), CV_8UC3);
  rng.fill(coarse, cv::RNG::UNIFORM, 0, 256);
  cv::resize(coarse, step.rgb, cv::Size(width, height), 0, 0, cv::INTER_LINEAR);
  cv::Mat noise(height, width, CV_8UC3);
  rng.fill(noise, cv::RNG::UNIFORM, 0, 6);
  step.rgb += noise;

  step.depth.create(height, width, CV_32FC1);
  const float table = 0.55f + 0.01f * static_cast<float>(index % 7);
  const float cx = static_cast<float>(rng.uniform(width / 4, 3 * width / 4));
  const float cy = static_cast<float>(rng.uniform(height / 4, 3 * height / 4));
  const float radius = static_cast<float>(height) / 6.0f;
  for (int r = 0; r < height; ++r) {
    float* row = step.depth.ptr<float>(r);
    for (int c = 0; c < width; ++c) {
      const float dx = static_cast<float>(c) - cx, dy = static_cast<float>(r) - cy;
      const bool on_object = dx * dx + dy * dy < radius * radius;
      row[c] = table + 0.0001f * static_cast<float>(r) - (on_object ? 0.04f : 0.0f) +
               static_cast<float>(rng.gaussian(0.0005));
    }
  }
  // Holes as a real sensor gives them: NaN, zero, and a far-away reading beyond uint16 mm.
  for (int k = 0; k < 50; ++k) {
    step.depth.at<float>(rng.uniform(0, height), rng.uniform(0, width)) =
        std::numeric_limits<float>::quiet_NaN();
    step.depth.at<float>(rng.uniform(0, height), rng.uniform(0, width)) = 0.0f;
  }
  step.depth.at<float>(0, 0) = 70.0f;

  if (index % 5 != 4) {  // every fifth step has no mask
    step.mask = cv::Mat::zeros(height, width, CV_8UC1);
    cv::circle(step.mask, cv::Point(static_cast<int>(cx), static_cast<int>(cy)),
               static_cast<int>(radius), cv::Scalar(1), cv::FILLED);  // nonzero, not 255
  }

  nlohmann::json candidates = nlohmann::json::array();
  const int count = rng.uniform(0, 6);
  for (int k = 0; k < count; ++k) {
    candidates.push_back(
        {{"x", rng.uniform(0.0, static_cast<double>(width))},
         {"y", rng.uniform(0.0, static_cast<double>(height))},
         {"width", rng.uniform(10.0, 60.0)},
         {"angle", rng.uniform(-1.5707, 1.5707)},
         {"quality", rng.uniform(0.0, 1.0)},
         {"criteria", {{"centre_on_mask", k % 2 == 0}, {"corners_off_hull", k != 1}}},
         {"terms", {{"centroid", 90.0 / (1.0 + k)}, {"width", 122.0 / (20.0 + k)}}},
         {"score", rng.uniform(0.0, 9.0)},
         {"decision", k == 0 ? "grasp" : "reject"}});
  }
  step.candidates = candidates;
  nlohmann::json pose = nlohmann::json::array();
  for (int k = 0; k < 16; ++k) pose.push_back(rng.uniform(-1.0, 1.0));
  step.meta = {{"object", "object_" + std::to_string(index / 12)},
               {"viewpoint", index % 12},
               {"camera_pose", pose},
               {"intrinsics",
                {{"width", width},
                 {"height", height},
                 {"fx", 615.0},
                 {"fy", 615.0},
                 {"cx", width / 2.0},
                 {"cy", height / 2.0}}},
               {"captured_at", "2024-01-01T00:00:00.000Z"},
               {"seed", seed}};
  step.summary = {{"object", index / 12},
                  {"viewpoint", index % 12},
                  {"decision", count > 0 ? "grasp" : "move"}};
  return step;
}

// Deterministic rectangles for annotation tests (every third step in the crash test).
inline std::vector<GraspRectangle> MakeAnnotation(std::uint64_t seed, int index) {
  cv::RNG rng(seed * 31ULL + static_cast<std::uint64_t>(index) + 5);
  std::vector<GraspRectangle> rectangles;
  for (int k = 0; k < 1 + index % 3; ++k) {
    ImageGrasp grasp;
    grasp.x = rng.uniform(10.0, 100.0);
    grasp.y = rng.uniform(10.0, 100.0);
    grasp.width = rng.uniform(5.0, 40.0);
    grasp.angle = rng.uniform(-1.5, 1.5);
    rectangles.push_back(ToRectangle(grasp));
  }
  return rectangles;
}

// Byte-exact equality of two images (NaN bit patterns included).
inline bool SameBytes(const cv::Mat& a, const cv::Mat& b) {
  if (a.type() != b.type() || a.size() != b.size()) return false;
  if (a.empty()) return true;
  const cv::Mat ca = a.isContinuous() ? a : a.clone();
  const cv::Mat cb = b.isContinuous() ? b : b.clone();
  return std::memcmp(ca.data, cb.data, ca.total() * ca.elemSize()) == 0;
}

// What reading back `written` must give; empty string when equal, else what differs.
inline std::string DiffStep(const StepData& written, const StepData& read) {
  if (!SameBytes(written.rgb, read.rgb)) return "rgb differs";
  if (!SameBytes(written.depth, read.depth)) return "depth differs";
  if (written.mask.empty() != read.mask.empty()) return "mask presence differs";
  if (!written.mask.empty()) {
    cv::Mat binary;
    cv::compare(written.mask, 0, binary, cv::CMP_NE);
    if (!SameBytes(binary, read.mask)) return "mask differs";
  }
  if (written.candidates != read.candidates) return "candidates differ";
  if (written.meta != read.meta) return "meta differs";
  if (written.summary != read.summary) return "summary differs";
  return {};
}

}  // namespace eta::testing
