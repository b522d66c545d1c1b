#include "sim/render/visualize.hpp"

#include <cmath>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "engine/core/error.hpp"

namespace eta::sim {

cv::Mat ColouriseDepth(const cv::Mat& depth, double min_m, double max_m, bool scale_bar) {
  if (depth.type() != CV_32FC1) Fail(ErrorKind::kInvalid, "depth image", "expects CV_32FC1 metres");
  const cv::Mat valid = (depth > 0.0f) & (depth == depth);  // NaN != NaN
  if (!(min_m < max_m)) {
    double lo = 0.0, hi = 0.0;
    if (cv::countNonZero(valid) > 0) cv::minMaxLoc(depth, &lo, &hi, nullptr, nullptr, valid);
    min_m = lo;
    max_m = hi > lo ? hi : lo + 1e-3;
  }
  cv::Mat scaled;
  // Near = 255 so the colour map puts near objects in warm colours.
  depth.convertTo(scaled, CV_8U, -255.0 / (max_m - min_m), 255.0 * max_m / (max_m - min_m));
  cv::Mat bgr;
  cv::applyColorMap(scaled, bgr, cv::COLORMAP_TURBO);
  bgr.setTo(cv::Scalar(0, 0, 0), ~valid);
  if (scale_bar) {
    const int bar_width = 14, margin = 8, top = 24, bottom = depth.rows - 24;
    const int x0 = depth.cols - bar_width - margin - 48;
    // One colour-map call for the whole bar: OpenCV rebuilds its lookup table on every call,
    // which per bar row cost more than the rest of the frame's visualisation.
    cv::Mat ramp(256, 1, CV_8U), palette;
    for (int v = 0; v < 256; ++v) ramp.at<uint8_t>(v) = static_cast<uint8_t>(v);
    cv::applyColorMap(ramp, palette, cv::COLORMAP_TURBO);
    for (int y = top; y < bottom; ++y) {
      const double t = 1.0 - static_cast<double>(y - top) / (bottom - top - 1);  // top = far
      const auto level = static_cast<int>(std::lround(255 * (1 - t)));
      cv::line(bgr, {x0, y}, {x0 + bar_width, y}, cv::Scalar(palette.at<cv::Vec3b>(level)), 1);
    }
    cv::rectangle(bgr, {x0, top}, {x0 + bar_width, bottom}, cv::Scalar(255, 255, 255), 1);
    char label[32];
    std::snprintf(label, sizeof(label), "%.3f m", max_m);
    cv::putText(bgr, label, {x0 - 10, top - 8}, cv::FONT_HERSHEY_SIMPLEX, 0.4, {255, 255, 255}, 1,
                cv::LINE_AA);
    std::snprintf(label, sizeof(label), "%.3f m", min_m);
    cv::putText(bgr, label, {x0 - 10, bottom + 16}, cv::FONT_HERSHEY_SIMPLEX, 0.4, {255, 255, 255},
                1, cv::LINE_AA);
  }
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  return rgb;
}

cv::Mat MaskToRgb(const cv::Mat& mask) {
  cv::Mat binary = mask != 0;
  cv::Mat rgb;
  cv::cvtColor(binary, rgb, cv::COLOR_GRAY2RGB);
  return rgb;
}

void WritePng(const std::filesystem::path& path, const cv::Mat& image) {
  if (image.empty()) Fail(ErrorKind::kInvalid, path.string(), "nothing to write (empty image)");
  std::error_code ec;
  if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path(), ec);
  cv::Mat out = image;
  if (image.type() == CV_8UC3) cv::cvtColor(image, out, cv::COLOR_RGB2BGR);
  bool ok = false;
  try {
    ok = cv::imwrite(path.string(), out);
  } catch (const cv::Exception& e) {
    Fail(ErrorKind::kIo, path.string(), std::string("cannot write PNG: ") + e.what());
  }
  if (!ok)
    Fail(ErrorKind::kIo, path.string(), "cannot write PNG (directory missing or not writable?)");
}

LineBatch FrustumLines(const Intrinsics& k, const CameraPose& pose, double depth_m,
                       const Eigen::Vector3f& colour) {
  LineBatch batch;
  batch.colour = colour;
  const Eigen::Vector3f apex = pose.position().cast<float>();
  const Eigen::Vector2d corners[4] = {
      {-0.5, -0.5}, {k.width - 0.5, -0.5}, {k.width - 0.5, k.height - 0.5}, {-0.5, k.height - 0.5}};
  Eigen::Vector3f far[4];
  for (int i = 0; i < 4; ++i) {
    far[i] = DeprojectWorld(k, pose, corners[i], depth_m).cast<float>();
    batch.points.push_back(apex);
    batch.points.push_back(far[i]);
  }
  for (int i = 0; i < 4; ++i) {
    batch.points.push_back(far[i]);
    batch.points.push_back(far[(i + 1) % 4]);
  }
  // A tick on the top edge shows which way is up in the image.
  const Eigen::Vector3f top_mid = 0.5f * (far[0] + far[1]);
  const Eigen::Vector3f up = (far[0] - far[3]).normalized() * static_cast<float>(depth_m * 0.15);
  batch.points.push_back(top_mid);
  batch.points.push_back(top_mid + up);
  return batch;
}

}  // namespace eta::sim

namespace eta::sim {
namespace {

cv::Point ToPoint(const Eigen::Vector2d& p) {
  return {static_cast<int>(std::lround(p.x())), static_cast<int>(std::lround(p.y()))};
}

}  // namespace

void DrawRectangle(cv::Mat& rgb, const GraspRectangle& r, const cv::Scalar& colour, int thickness) {
  for (int i = 0; i < 4; ++i) {
    // Edges 1->2 and 3->0 run across the closing axis: the finger ends.
    const bool finger = i == 1 || i == 3;
    cv::line(rgb, ToPoint(r.corners[static_cast<size_t>(i)]),
             ToPoint(r.corners[static_cast<size_t>((i + 1) % 4)]), colour,
             finger ? thickness + 1 : std::max(1, thickness - 1), cv::LINE_AA);
  }
}

cv::Mat DrawViewReport(const cv::Mat& rgb, const std::vector<GraspRectangle>& truth,
                       const ViewDecision* decision, const std::vector<LabelledGrasp>& extra) {
  cv::Mat out = rgb.clone();
  for (const auto& rectangle : truth) DrawRectangle(out, rectangle, {70, 110, 255}, 1);
  if (decision != nullptr) {
    if (!decision->hull.polygon.empty()) {
      cv::polylines(out, decision->hull.polygon, true, {0, 230, 230}, 1, cv::LINE_AA);
      cv::circle(out, ToPoint(decision->hull.centroid), 3, {0, 230, 230}, cv::FILLED);
    }
    for (const auto& c : decision->candidates) {
      if (!c.kept) DrawRectangle(out, c.rectangle, {150, 40, 40}, 1);
    }
    for (const auto& c : decision->candidates) {
      if (c.kept) DrawRectangle(out, c.rectangle, {40, 220, 60}, 1);
    }
    if (const CandidateRecord* best = decision->best_candidate())
      DrawRectangle(out, best->rectangle, {255, 230, 0}, 2);
  }
  for (const auto& e : extra) {
    if (!(e.grasp.width > 0.0)) continue;
    DrawRectangle(out, ToRectangle(e.grasp), e.colour, 2);
    cv::putText(out, e.label, ToPoint(e.grasp.centre()) + cv::Point(8, -8),
                cv::FONT_HERSHEY_SIMPLEX, 0.45, e.colour, 1, cv::LINE_AA);
  }
  return out;
}

}  // namespace eta::sim
