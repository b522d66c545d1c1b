#include "engine/gnet/processing.hpp"

#include <opencv2/imgproc.hpp>
#include <opencv2/photo.hpp>

#include <algorithm>
#include <cmath>
#include <opencv2/core/utility.hpp>

#include "engine/core/error.hpp"

namespace eta {

cv::Point CentredCropOrigin(cv::Size image) {
  return {(image.width - kGnetCropSize) / 2, (image.height - kGnetCropSize) / 2};
}

void CheckCropWindow(cv::Size image, cv::Point origin, const char* what) {
  if (origin.x < 0 || origin.y < 0 || origin.x + kGnetCropSize > image.width ||
      origin.y + kGnetCropSize > image.height) {
    Fail(ErrorKind::kInvalid, what,
         "the 300x300 crop at (" + std::to_string(origin.x) + ", " + std::to_string(origin.y) +
             ") does not fit in the " + std::to_string(image.width) + "x" +
             std::to_string(image.height) + " image");
  }
}

cv::Mat InpaintDepth(const cv::Mat& depth) {
  if (depth.empty() || depth.type() != CV_32FC1) {
    Fail(ErrorKind::kInvalid, "depth", "expected a non-empty CV_32FC1 image (metres)");
  }
  // OpenCV's inpainting mishandles the image border; GG-CNN pads by one reflected pixel first.
  cv::Mat padded;
  cv::copyMakeBorder(depth, padded, 1, 1, 1, 1, cv::BORDER_DEFAULT);
  cv::Mat mask(padded.size(), CV_8UC1);
  float scale = 0.0f;
  int missing = 0;
  for (int r = 0; r < padded.rows; ++r) {
    float* row = padded.ptr<float>(r);
    uchar* m = mask.ptr<uchar>(r);
    for (int c = 0; c < padded.cols; ++c) {
      const bool hole = !std::isfinite(row[c]) || row[c] == 0.0f;
      m[c] = hole ? 1 : 0;
      if (hole) {
        row[c] = 0.0f;
        ++missing;
      } else {
        scale = std::max(scale, std::abs(row[c]));
      }
    }
  }
  if (scale == 0.0f) Fail(ErrorKind::kInvalid, "depth", "no valid depth reading in the crop");
  // Scaled to [-1, 1] "to keep OpenCV happy": float32 division, then multiplication back, as the
  // reference does (element-wise loops: OpenCV's Mat / scalar multiplies by the reciprocal).
  for (int r = 0; r < padded.rows; ++r) {
    float* row = padded.ptr<float>(r);
    for (int c = 0; c < padded.cols; ++c) row[c] = row[c] / scale;
  }
  cv::Mat filled;
  if (missing > 0) {
    cv::inpaint(padded, mask, filled, 1.0, cv::INPAINT_NS);
  } else {
    filled = padded;  // cv::inpaint with an empty mask returns its input unchanged
  }
  cv::Mat out(depth.size(), CV_32FC1);
  for (int r = 0; r < out.rows; ++r) {
    const float* in = filled.ptr<float>(r + 1) + 1;
    float* o = out.ptr<float>(r);
    for (int c = 0; c < out.cols; ++c) o[c] = in[c] * scale;
  }
  return out;
}

cv::Mat NormaliseDepth(const cv::Mat& depth) {
  const float mean = static_cast<float>(cv::mean(depth)[0]);
  cv::Mat out = depth - mean;
  cv::min(out, 1.0f, out);
  cv::max(out, -1.0f, out);
  return out;
}

std::vector<cv::Mat> NormaliseRgb(const cv::Mat& rgb) {
  if (rgb.empty() || rgb.type() != CV_8UC3) {
    Fail(ErrorKind::kInvalid, "rgb", "expected a non-empty CV_8UC3 image (RGB order)");
  }
  cv::Mat scaled;
  rgb.convertTo(scaled, CV_32FC3, 1.0 / 255.0);
  const cv::Scalar channel_means = cv::mean(scaled);
  const float mean =
      static_cast<float>((channel_means[0] + channel_means[1] + channel_means[2]) / 3.0);
  std::vector<cv::Mat> planes;
  cv::split(scaled, planes);
  for (cv::Mat& plane : planes) plane -= mean;
  return planes;
}

std::vector<cv::Mat> PrepareGnetInput(const cv::Mat& depth, cv::Point crop_origin,
                                      const cv::Mat& rgb, int channels) {
  if (channels != 1 && channels != 4) {
    Fail(ErrorKind::kInvalid, "GNet input",
         "channels must be 1 or 4, got " + std::to_string(channels));
  }
  if (depth.empty() || depth.type() != CV_32FC1) {
    Fail(ErrorKind::kInvalid, "depth", "expected a non-empty CV_32FC1 image (metres)");
  }
  CheckCropWindow(depth.size(), crop_origin, "depth");
  const cv::Rect window(crop_origin.x, crop_origin.y, kGnetCropSize, kGnetCropSize);
  std::vector<cv::Mat> planes = {NormaliseDepth(InpaintDepth(depth(window)))};
  if (channels == 4) {
    if (rgb.empty())
      Fail(ErrorKind::kInvalid, "rgb", "this network takes RGB-D input: an RGB image is required");
    if (rgb.size() != depth.size()) {
      Fail(ErrorKind::kInvalid, "rgb", "colour and depth image sizes differ");
    }
    for (cv::Mat& plane : NormaliseRgb(rgb(window))) planes.push_back(plane);
  }
  return planes;
}

cv::Mat GaussianFilterNearest(const cv::Mat& image, double sigma) {
  if (image.empty() || image.channels() != 1) {
    Fail(ErrorKind::kInvalid, "gaussian filter", "expected a non-empty single-channel image");
  }
  if (!(sigma > 0.0)) Fail(ErrorKind::kInvalid, "gaussian filter", "sigma must be > 0");
  const int radius = static_cast<int>(4.0 * sigma + 0.5);
  // The kernel is built in double (scipy's truncate = 4 and normalisation) and applied in float:
  // the vectorised float path is ~4x faster and differs from scipy's float64 filter by ~1e-7,
  // far inside the 1e-4 the outputs must match.
  cv::Mat kernel(2 * radius + 1, 1, CV_64F);
  double sum = 0.0;
  for (int i = -radius; i <= radius; ++i) {
    const double v = std::exp(-0.5 / (sigma * sigma) * static_cast<double>(i) * i);
    kernel.at<double>(i + radius) = v;
    sum += v;
  }
  kernel /= sum;
  cv::Mat kernel32, input, out;
  kernel.convertTo(kernel32, CV_32F);
  image.convertTo(input, CV_32F);
  cv::sepFilter2D(input, out, CV_32F, kernel32, kernel32, cv::Point(-1, -1), 0.0,
                  cv::BORDER_REPLICATE);
  return out;
}

GraspMaps PostProcessMaps(const GnetRawMaps& raw) {
  for (const cv::Mat* m : {&raw.quality, &raw.cos2, &raw.sin2, &raw.width}) {
    if (m->empty() || m->type() != CV_32FC1 || m->size() != raw.quality.size()) {
      Fail(ErrorKind::kInvalid, "GNet maps", "expected four equally sized CV_32FC1 maps");
    }
  }
  // The three maps are independent: angle (atan2 + blur, the longest) on one worker, quality and
  // width on another. Each task writes only its own output, so the result does not depend on the
  // scheduling.
  GraspMaps maps;
  cv::parallel_for_(cv::Range(0, 2), [&](const cv::Range& tasks) {
    for (int task = tasks.start; task < tasks.end; ++task) {
      if (task == 0) {
        cv::Mat angle(raw.quality.size(), CV_32FC1);
        for (int r = 0; r < angle.rows; ++r) {
          const float* s = raw.sin2.ptr<float>(r);
          const float* c = raw.cos2.ptr<float>(r);
          float* a = angle.ptr<float>(r);
          for (int k = 0; k < angle.cols; ++k) a[k] = std::atan2(s[k], c[k]) / 2.0f;
        }
        maps.angle = GaussianFilterNearest(angle, 2.0);
      } else {
        maps.quality = GaussianFilterNearest(raw.quality, 2.0);
        maps.width = GaussianFilterNearest(raw.width * 150.0f, 1.0);
      }
    }
  });
  return maps;
}

std::vector<cv::Point> PeakLocalMax(const cv::Mat& image, const PeakSettings& settings,
                                    int num_peaks) {
  if (image.empty() || image.type() != CV_32FC1) {
    Fail(ErrorKind::kInvalid, "peak_local_max", "expected a non-empty CV_32FC1 image");
  }
  if (settings.min_distance < 1)
    Fail(ErrorKind::kInvalid, "peak_local_max", "min_distance must be >= 1");
  if (num_peaks <= 0) return {};
  const int d = settings.min_distance;
  cv::Mat local_max;
  cv::dilate(image, local_max,
             cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * d + 1, 2 * d + 1)),
             cv::Point(-1, -1), 1, cv::BORDER_REPLICATE);
  struct Candidate {
    float value;
    int row, col;
  };
  std::vector<Candidate> candidates;
  bool trivial = true;  // every pixel its own local maximum (a constant image)
  for (int r = 0; r < image.rows; ++r) {
    const float* v = image.ptr<float>(r);
    const float* m = local_max.ptr<float>(r);
    for (int c = 0; c < image.cols; ++c) {
      const bool is_max = v[c] == m[c];
      trivial = trivial && is_max;
      if (is_max && v[c] > settings.threshold_abs && r >= d && r < image.rows - d && c >= d &&
          c < image.cols - d) {
        candidates.push_back({v[c], r, c});
      }
    }
  }
  if (trivial) return {};
  std::stable_sort(candidates.begin(), candidates.end(),
                   [](const Candidate& a, const Candidate& b) { return a.value > b.value; });
  std::vector<cv::Point> peaks;
  for (const Candidate& candidate : candidates) {
    const bool too_close = std::any_of(peaks.begin(), peaks.end(), [&](const cv::Point& p) {
      return std::max(std::abs(p.y - candidate.row), std::abs(p.x - candidate.col)) < d;
    });
    if (too_close) continue;
    peaks.emplace_back(candidate.col, candidate.row);
    if (static_cast<int>(peaks.size()) >= num_peaks) break;
  }
  return peaks;
}

std::vector<ImageGrasp> DetectGrasps(const GraspMaps& maps, int top_n, cv::Point crop_origin,
                                     const PeakSettings& settings) {
  std::vector<ImageGrasp> grasps;
  for (const cv::Point& peak : PeakLocalMax(maps.quality, settings, top_n)) {
    ImageGrasp g;
    g.x = peak.x + crop_origin.x;
    g.y = peak.y + crop_origin.y;
    g.angle = WrapGraspAngle(maps.angle.at<float>(peak));
    g.width = maps.width.at<float>(peak);
    g.jaw = g.width / 2.0;
    g.quality = maps.quality.at<float>(peak);
    grasps.push_back(g);
  }
  return grasps;
}

}  // namespace eta
