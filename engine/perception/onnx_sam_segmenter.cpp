#include "engine/perception/onnx_sam_segmenter.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <opencv2/dnn.hpp>
#include <opencv2/imgproc.hpp>
#include <utility>
#include <vector>

#include "engine/core/error.hpp"

namespace eta {
namespace {

// Segment Anything's pixel normalisation (RGB, 0..255 units).
const cv::Scalar kSamMean(123.675, 116.28, 103.53);
const cv::Scalar kSamStd(58.395, 57.12, 57.375);

cv::dnn::Net LoadOnnx(const std::string& path, const char* role) {
  const std::string where = std::string("OnnxSamSegmenter ") + role + " '" + path + "'";
  if (path.empty()) Fail(ErrorKind::kNotFound, where, "no model path given");
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) Fail(ErrorKind::kNotFound, where, "file does not exist");
  if (!std::filesystem::is_regular_file(path, ec)) {
    Fail(ErrorKind::kNotFound, where, "not a regular file");
  }
  cv::dnn::Net net;
  try {
    net = cv::dnn::readNetFromONNX(path);
  } catch (const cv::Exception& e) {
    Fail(ErrorKind::kParse, where, std::string("not a readable ONNX model: ") + e.what());
  }
  if (net.empty()) Fail(ErrorKind::kParse, where, "ONNX model has no layers");
  net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
  net.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
  return net;
}

cv::Mat Tensor(const std::vector<int>& shape, const std::vector<float>& values) {
  cv::Mat m(static_cast<int>(shape.size()), shape.data(), CV_32F);
  std::copy(values.begin(), values.end(), m.ptr<float>());
  return m;
}

}  // namespace

struct OnnxSamSegmenter::Impl {
  OnnxSamSettings settings;
  cv::dnn::Net encoder;
  cv::dnn::Net decoder;
  bool two_stage = false;

  // The padded, normalised encoder input and the resize scale applied to the frame.
  cv::Mat Preprocess(const cv::Mat& rgb, double& scale, cv::Size& resized) const {
    const int s = settings.input_size;
    scale = static_cast<double>(s) / std::max(rgb.cols, rgb.rows);
    resized = cv::Size(static_cast<int>(rgb.cols * scale + 0.5),
                       static_cast<int>(rgb.rows * scale + 0.5));
    resized.width = std::clamp(resized.width, 1, s);
    resized.height = std::clamp(resized.height, 1, s);
    cv::Mat image;
    cv::resize(rgb, image, resized, 0, 0, cv::INTER_LINEAR);
    image.convertTo(image, CV_32FC3);
    if (settings.normalize) {
      cv::subtract(image, kSamMean, image);
      cv::divide(image, kSamStd, image);
    }
    cv::copyMakeBorder(image, image, 0, s - resized.height, 0, s - resized.width,
                       cv::BORDER_CONSTANT, cv::Scalar::all(0));
    return cv::dnn::blobFromImage(image);  // NCHW float, channels kept in RGB order
  }

  void SetPointPrompt(cv::dnn::Net& net, const Eigen::Vector2d& point, double scale,
                      const cv::Size& original) const {
    // SAM's ONNX decoder expects a padding point (0, 0) with label -1 when no box is given.
    net.setInput(Tensor({1, 2, 2}, {static_cast<float>(point.x() * scale),
                                    static_cast<float>(point.y() * scale), 0.f, 0.f}),
                 settings.point_coords_input);
    net.setInput(Tensor({1, 2}, {1.f, -1.f}), settings.point_labels_input);
    if (!settings.mask_input.empty()) {
      net.setInput(cv::Mat(std::vector<int>{1, 1, 256, 256}, CV_32F, cv::Scalar(0)),
                   settings.mask_input);
    }
    if (!settings.has_mask_input.empty()) {
      net.setInput(Tensor({1}, {0.f}), settings.has_mask_input);
    }
    if (!settings.orig_size_input.empty()) {
      net.setInput(
          Tensor({2}, {static_cast<float>(original.height), static_cast<float>(original.width)}),
          settings.orig_size_input);
    }
  }

  // Logits [1, K, H, W] (+ optional scores [1, K]) -> the best channel at the frame's size.
  cv::Mat PickMask(const cv::Mat& masks, const cv::Mat* scores, const cv::Size& original,
                   const cv::Size& resized) const {
    if (masks.dims != 4 || masks.size[0] != 1 || masks.size[1] < 1) {
      Fail(ErrorKind::kRuntime, "OnnxSamSegmenter",
           "mask output must have shape [1, K, H, W], got " + std::to_string(masks.dims) +
               " dimensions");
    }
    const int channels = masks.size[1], h = masks.size[2], w = masks.size[3];
    int best = 0;
    if (scores != nullptr && !scores->empty() && static_cast<int>(scores->total()) == channels) {
      const float* s = scores->ptr<float>();
      best = static_cast<int>(std::max_element(s, s + channels) - s);
    }
    cv::Mat logits(h, w, CV_32F, const_cast<float*>(masks.ptr<float>(0, best)));
    cv::Mat out;
    if (h == original.height && w == original.width) {
      out = logits.clone();
    } else {
      // The logits cover the padded input square: undo padding, then the resize.
      const int s = settings.input_size;
      cv::Mat square;
      cv::resize(logits, square, cv::Size(s, s), 0, 0, cv::INTER_LINEAR);
      cv::resize(square(cv::Rect(0, 0, resized.width, resized.height)), out, original, 0, 0,
                 cv::INTER_LINEAR);
    }
    cv::Mat mask;
    cv::compare(out, cv::Scalar(settings.mask_threshold), mask, cv::CMP_GT);
    return mask;
  }
};

OnnxSamSegmenter::OnnxSamSegmenter(OnnxSamSettings settings) : impl_(std::make_unique<Impl>()) {
  if (settings.input_size < 16 || settings.input_size > 4096) {
    Fail(ErrorKind::kInvalid, "OnnxSamSettings.input_size", "must be in [16, 4096]");
  }
  if (!std::isfinite(settings.mask_threshold)) {
    Fail(ErrorKind::kInvalid, "OnnxSamSettings.mask_threshold", "must be finite");
  }
  if (settings.masks_output.empty()) {
    Fail(ErrorKind::kInvalid, "OnnxSamSettings.masks_output", "needs the mask output's name");
  }
  impl_->settings = std::move(settings);
  impl_->encoder = LoadOnnx(impl_->settings.encoder_path,
                            impl_->settings.decoder_path.empty() ? "model" : "encoder");
  if (!impl_->settings.decoder_path.empty()) {
    impl_->decoder = LoadOnnx(impl_->settings.decoder_path, "decoder");
    impl_->two_stage = true;
  }
}

OnnxSamSegmenter::~OnnxSamSegmenter() = default;

std::string OnnxSamSegmenter::name() const {
  return "sam-onnx(" + std::filesystem::path(impl_->settings.encoder_path).filename().string() +
         ")";
}

cv::Mat OnnxSamSegmenter::Segment(const Frame& frame) {
  const cv::Mat& rgb = frame.rgb;
  if (rgb.empty() || rgb.type() != CV_8UC3) {
    Fail(ErrorKind::kInvalid, "OnnxSamSegmenter", "frame needs a CV_8UC3 RGB image");
  }
  const OnnxSamSettings& s = impl_->settings;
  const cv::Size original = rgb.size();
  // The viewpoints look at the object centre: prompt at the principal point when the
  // intrinsics describe this image, else the image centre.
  const Intrinsics& k = frame.intrinsics;
  const Eigen::Vector2d prompt = (k.Valid() && k.width == rgb.cols && k.height == rgb.rows)
                                     ? Eigen::Vector2d(k.cx, k.cy)
                                     : Eigen::Vector2d((rgb.cols - 1) / 2.0, (rgb.rows - 1) / 2.0);
  double scale = 1.0;
  cv::Size resized;
  cv::Mat mask;
  try {
    const cv::Mat input = impl_->Preprocess(rgb, scale, resized);
    impl_->encoder.setInput(input, s.image_input);
    std::vector<cv::Mat> outputs;
    std::vector<std::string> names{s.masks_output};
    if (impl_->two_stage) {
      const cv::Mat embeddings = impl_->encoder.forward().clone();
      impl_->decoder.setInput(embeddings, s.embeddings_input);
      impl_->SetPointPrompt(impl_->decoder, prompt, scale, original);
      if (!s.iou_output.empty()) names.push_back(s.iou_output);
      impl_->decoder.forward(outputs, names);
    } else {
      if (s.single_model_takes_points)
        impl_->SetPointPrompt(impl_->encoder, prompt, scale, original);
      if (!s.iou_output.empty() && s.single_model_takes_points) names.push_back(s.iou_output);
      impl_->encoder.forward(outputs, names);
    }
    if (outputs.empty()) Fail(ErrorKind::kRuntime, "OnnxSamSegmenter", "model returned no output");
    mask =
        impl_->PickMask(outputs[0], outputs.size() > 1 ? &outputs[1] : nullptr, original, resized);
  } catch (const cv::Exception& e) {
    Fail(ErrorKind::kRuntime, "OnnxSamSegmenter '" + s.encoder_path + "'",
         std::string("inference failed: ") + e.what());
  }

  // Keep the component under the prompt (SAM may add detached fragments), else the largest.
  cv::Mat labels, stats, centroids;
  const int count = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
  if (count <= 2) return mask;
  const cv::Point p(std::clamp(static_cast<int>(std::lround(prompt.x())), 0, mask.cols - 1),
                    std::clamp(static_cast<int>(std::lround(prompt.y())), 0, mask.rows - 1));
  int keep = labels.at<int>(p);
  if (keep == 0) {
    keep = 1;
    for (int i = 2; i < count; ++i) {
      if (stats.at<int>(i, cv::CC_STAT_AREA) > stats.at<int>(keep, cv::CC_STAT_AREA)) keep = i;
    }
  }
  cv::compare(labels, cv::Scalar(keep), mask, cv::CMP_EQ);
  return mask;
}

}  // namespace eta
