// The acceptance check of `eta predict` on the two reference Cornell images with the reference
// GG-CNN weights (crop origin 170,90).
//
// There is no PyTorch / NumPy / scikit-image here, so the reference PyTorch pipeline cannot be
// run. What this test does instead: an independent, deliberately naive re-implementation of
// GG-CNN's published pipeline — stock torch::nn layers (ConvTranspose2d ...) exactly as
// models/ggcnn.py declares them, DepthImage.inpaint / normalise written out from image.py, the
// Gaussian blur as scipy.ndimage.gaussian_filter defines it (per-axis clamped-index correlation in
// double), peak_local_max by brute-force window maxima — and the product's fast path
// (GraspDetector: sub-pixel transposed convolutions, OpenCV filters) must agree with it within the
// acceptance tolerances (peaks 1 px, angle 0.01 rad, length 0.5 px, quality 1e-3).
//
// Checkable here: the weights load with the published names and shapes and equal the archive's
// raw storages (state_dict_test), the layer arithmetic equals stock libtorch, and every pre/post
// step follows the reference definitions. Not checkable: bit-level agreement with the numbers a
// PyTorch + scikit-image run would print (float summation order, library versions); and
// scikit-image versions differ on ties (see processing.hpp) — with no plateau peaks here that
// does not arise. Sanity checks: qualities in (0, 1), peaks on the object (nearer than the table).
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/photo.hpp>

#include <algorithm>
#include <cstdio>

#include "engine/dataset/images.hpp"
#include "engine/gnet/detector.hpp"
#include "engine/gnet/state_dict.hpp"
#include "tests/engine/gnet/test_support.hpp"

#include <torch/torch.h>

namespace eta {
namespace {

using torch::nn::Conv2d;
using torch::nn::Conv2dOptions;
using torch::nn::ConvTranspose2d;
using torch::nn::ConvTranspose2dOptions;

// models/ggcnn.py, layer for layer.
struct ReferenceGgcnn : torch::nn::Module {
  ReferenceGgcnn()
      : conv1(register_module("conv1", Conv2d(Conv2dOptions(1, 32, 9).stride(3).padding(3)))),
        conv2(register_module("conv2", Conv2d(Conv2dOptions(32, 16, 5).stride(2).padding(2)))),
        conv3(register_module("conv3", Conv2d(Conv2dOptions(16, 8, 3).stride(2).padding(1)))),
        convt1(register_module(
            "convt1", ConvTranspose2d(
                          ConvTranspose2dOptions(8, 8, 3).stride(2).padding(1).output_padding(1)))),
        convt2(register_module(
            "convt2",
            ConvTranspose2d(
                ConvTranspose2dOptions(8, 16, 5).stride(2).padding(2).output_padding(1)))),
        convt3(register_module(
            "convt3",
            ConvTranspose2d(
                ConvTranspose2dOptions(16, 32, 9).stride(3).padding(3).output_padding(1)))),
        pos_output(register_module("pos_output", Conv2d(Conv2dOptions(32, 1, 2)))),
        cos_output(register_module("cos_output", Conv2d(Conv2dOptions(32, 1, 2)))),
        sin_output(register_module("sin_output", Conv2d(Conv2dOptions(32, 1, 2)))),
        width_output(register_module("width_output", Conv2d(Conv2dOptions(32, 1, 2)))) {}

  std::array<torch::Tensor, 4> forward(torch::Tensor x) {
    x = torch::relu(conv1(x));
    x = torch::relu(conv2(x));
    x = torch::relu(conv3(x));
    x = torch::relu(convt1(x));
    x = torch::relu(convt2(x));
    x = torch::relu(convt3(x));
    return {pos_output(x), cos_output(x), sin_output(x), width_output(x)};
  }

  Conv2d conv1, conv2, conv3;
  ConvTranspose2d convt1, convt2, convt3;
  Conv2d pos_output, cos_output, sin_output, width_output;
};

using Image = std::vector<std::vector<double>>;  // [row][col]

Image FromTensor(const torch::Tensor& t) {
  const torch::Tensor m = t.squeeze().to(torch::kDouble).contiguous();
  Image out(m.size(0), std::vector<double>(m.size(1)));
  for (int64_t r = 0; r < m.size(0); ++r) {
    for (int64_t c = 0; c < m.size(1); ++c) out[r][c] = m[r][c].item<double>();
  }
  return out;
}

// scipy.ndimage.gaussian_filter(mode='nearest', truncate=4.0).
Image Gaussian(const Image& in, double sigma) {
  const int radius = static_cast<int>(4.0 * sigma + 0.5);
  std::vector<double> w;
  double sum = 0;
  for (int i = -radius; i <= radius; ++i) {
    w.push_back(std::exp(-0.5 / (sigma * sigma) * i * i));
    sum += w.back();
  }
  for (double& v : w) v /= sum;
  const int rows = static_cast<int>(in.size()), cols = static_cast<int>(in[0].size());
  Image a = in, b = in;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      double acc = 0;
      for (int k = -radius; k <= radius; ++k)
        acc += w[k + radius] * in[std::clamp(r + k, 0, rows - 1)][c];
      a[r][c] = acc;
    }
  }
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      double acc = 0;
      for (int k = -radius; k <= radius; ++k)
        acc += w[k + radius] * a[r][std::clamp(c + k, 0, cols - 1)];
      b[r][c] = acc;
    }
  }
  return b;
}

struct Peak {
  int row, col;
  double value;
};

// peak_local_max(min_distance=20, threshold_abs=0.2, exclude_border=True, num_peaks=n).
std::vector<Peak> PeakLocalMaxBruteForce(const Image& q, int n) {
  const int d = 20, rows = static_cast<int>(q.size()), cols = static_cast<int>(q[0].size());
  std::vector<Peak> candidates;
  for (int r = d; r < rows - d; ++r) {
    for (int c = d; c < cols - d; ++c) {
      double window_max = -1e300;
      for (int rr = r - d; rr <= r + d; ++rr) {
        for (int cc = c - d; cc <= c + d; ++cc) window_max = std::max(window_max, q[rr][cc]);
      }
      if (q[r][c] == window_max && q[r][c] > 0.2) candidates.push_back({r, c, q[r][c]});
    }
  }
  std::stable_sort(candidates.begin(), candidates.end(),
                   [](const Peak& a, const Peak& b) { return a.value > b.value; });
  std::vector<Peak> peaks;
  for (const Peak& p : candidates) {
    bool spaced = true;
    for (const Peak& k : peaks)
      spaced = spaced && std::max(std::abs(k.row - p.row), std::abs(k.col - p.col)) >= d;
    if (spaced && static_cast<int>(peaks.size()) < n) peaks.push_back(p);
  }
  return peaks;
}

struct ReferenceGrasp {
  int row, col;
  double angle, length, quality;
};

std::vector<ReferenceGrasp> ReferencePipeline(const std::filesystem::path& weights,
                                              const std::filesystem::path& depth_tiff, int left,
                                              int top, int n) {
  ReferenceGgcnn net;
  {
    torch::NoGradGuard no_grad;
    const StateDict state = ReadStateDictArchive(weights).state;
    for (auto& p : net.named_parameters()) {
      const NamedTensor* t = state.Find(p.key());
      EXPECT_NE(t, nullptr) << p.key();
      p.value().copy_(torch::from_blob(const_cast<float*>(t->values.data()), t->shape));
    }
  }
  // DepthImage.from_tiff + crop((top, left), (top + 300, left + 300)).
  const cv::Mat full = cv::imread(depth_tiff.string(), cv::IMREAD_UNCHANGED);
  EXPECT_EQ(full.type(), CV_32FC1);
  cv::Mat img = full(cv::Rect(left, top, 300, 300)).clone();
  // DepthImage.inpaint (missing = 0 or NaN).
  cv::copyMakeBorder(img, img, 1, 1, 1, 1, cv::BORDER_DEFAULT);
  cv::Mat mask(img.size(), CV_8UC1);
  float scale = 0;
  for (int r = 0; r < img.rows; ++r) {
    for (int c = 0; c < img.cols; ++c) {
      float& v = img.at<float>(r, c);
      mask.at<uchar>(r, c) = (std::isnan(v) || v == 0.0f) ? 1 : 0;
      if (std::isnan(v)) v = 0.0f;
      scale = std::max(scale, std::abs(v));
    }
  }
  for (int r = 0; r < img.rows; ++r) {
    for (int c = 0; c < img.cols; ++c) img.at<float>(r, c) = img.at<float>(r, c) / scale;
  }
  cv::Mat inpainted;
  cv::inpaint(img, mask, inpainted, 1, cv::INPAINT_NS);
  img = inpainted(cv::Rect(1, 1, 300, 300)).clone();
  for (int r = 0; r < 300; ++r) {
    for (int c = 0; c < 300; ++c) img.at<float>(r, c) = img.at<float>(r, c) * scale;
  }
  // DepthImage.normalise: clip(img - img.mean(), -1, 1).
  double mean = 0;
  for (int r = 0; r < 300; ++r) {
    for (int c = 0; c < 300; ++c) mean += img.at<float>(r, c);
  }
  mean /= 90000.0;
  torch::Tensor x = torch::empty({1, 1, 300, 300});
  for (int r = 0; r < 300; ++r) {
    for (int c = 0; c < 300; ++c) {
      x[0][0][r][c] = std::clamp(img.at<float>(r, c) - static_cast<float>(mean), -1.0f, 1.0f);
    }
  }
  // Network and post_process_output.
  torch::NoGradGuard no_grad;
  const auto out = net.forward(x);
  const Image q = Gaussian(FromTensor(out[0]), 2.0);
  const Image angle = Gaussian(FromTensor(torch::atan2(out[2], out[1]) / 2.0), 2.0);
  const Image width = Gaussian(FromTensor(out[3] * 150.0), 1.0);
  std::vector<ReferenceGrasp> grasps;
  for (const Peak& p : PeakLocalMaxBruteForce(q, n)) {
    grasps.push_back(
        {p.row + top, p.col + left, angle[p.row][p.col], width[p.row][p.col], q[p.row][p.col]});
  }
  return grasps;
}

TEST(CornellReference, PredictMatchesTheReferencePipeline) {
  const auto weights = test::ReferenceWeights();
  if (!weights) GTEST_SKIP() << "reference data (ETA_SHARED_DIR) not available";
  const auto cornell = *test::SharedDir() / "reference/cornell";
  GraspDetector detector = GraspDetector::Load(*weights);
  constexpr int kTop = 5;
  double max_peak = 0, max_angle = 0, max_length = 0, max_quality = 0;
  for (const char* image : {"pcd0100", "pcd0101"}) {
    const auto depth_path = cornell / (std::string(image) + "d.tiff");
    const std::vector<ReferenceGrasp> expected =
        ReferencePipeline(*weights, depth_path, 170, 90, kTop);
    const cv::Mat depth = ReadDepthImage(depth_path);
    const std::vector<ImageGrasp> actual =
        detector.Predict(depth, cv::Point(170, 90), cv::Mat(), kTop);
    ASSERT_FALSE(expected.empty()) << image;
    ASSERT_EQ(actual.size(), expected.size()) << image;
    cv::Mat table;
    depth(cv::Rect(170, 90, 300, 300)).clone().reshape(1, 1).copyTo(table);
    cv::sort(table, table, cv::SORT_EVERY_ROW | cv::SORT_ASCENDING);
    const float median = table.at<float>(0, table.cols / 2);
    for (size_t i = 0; i < expected.size(); ++i) {
      const ReferenceGrasp& e = expected[i];
      const ImageGrasp& a = actual[i];
      std::printf(
          "%s #%zu: row %d col %d angle %.4f length %.3f quality %.4f | fast: row %.0f col %.0f "
          "angle %.4f length %.3f quality %.4f\n",
          image, i, e.row, e.col, e.angle, e.length, e.quality, a.y, a.x, a.angle, a.width,
          a.quality);
      max_peak = std::max({max_peak, std::abs(a.y - e.row), std::abs(a.x - e.col)});
      max_angle = std::max(max_angle, GraspAngleDistance(a.angle, e.angle));
      max_length = std::max(max_length, std::abs(a.width - e.length));
      max_quality = std::max(max_quality, std::abs(a.quality - e.quality));
      EXPECT_LE(std::abs(a.y - e.row), 1.0) << image << " #" << i;
      EXPECT_LE(std::abs(a.x - e.col), 1.0) << image << " #" << i;
      EXPECT_LE(GraspAngleDistance(a.angle, e.angle), 0.01) << image << " #" << i;
      EXPECT_LE(std::abs(a.width - e.length), 0.5) << image << " #" << i;
      EXPECT_LE(std::abs(a.quality - e.quality), 1e-3) << image << " #" << i;
      EXPECT_NEAR(a.JawSize(), a.width / 2, 1e-9);
      // Sanity: a quality in (0, 1), and the best grasp lies on the object (nearer than the table).
      EXPECT_GT(a.quality, 0.2);
      EXPECT_LT(a.quality, 1.0);
      if (i == 0) {
        EXPECT_LT(depth.at<float>(static_cast<int>(a.y), static_cast<int>(a.x)), median - 0.005f)
            << image;
      }
    }
  }
  std::printf("max deviation: peak %.0f px, angle %.2e rad, length %.2e px, quality %.2e\n",
              max_peak, max_angle, max_length, max_quality);
}

}  // namespace
}  // namespace eta
