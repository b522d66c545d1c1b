#pragma once
// A SAM-family ONNX segmenter run through OpenCV's DNN module, prompted with one foreground
// point at the image centre (where every viewpoint looks at the object).
//
// Two layouts:
// - encoder + decoder, the Segment Anything export contract (segment-anything's
//   scripts/export_onnx_model.py; MobileSAM / EfficientViT-SAM exports follow it): the encoder
//   takes the RGB image resized so its longest side is `input_size`, normalised with SAM's pixel
//   mean / std and zero-padded to input_size^2 (NCHW float); it returns the image embeddings.
//   The decoder takes image_embeddings, point_coords [1, 2, 2] (the prompt plus SAM's padding
//   point), point_labels [1, 2] (1, -1), mask_input [1, 1, 256, 256] zeros, has_mask_input [0]
//   and orig_im_size [h, w]; it returns mask logits ("masks") at the original size and, when
//   present, "iou_predictions" to pick the best of several masks.
// - a single model (decoder_path empty): input `image_input` = the preprocessed image as above,
//   plus the point prompt inputs when their names are set; output mask logits [1, K, h, w] for
//   the padded input square (or any size: they are resized to it), best by iou when available.
// Masks are logits > mask_threshold, then the connected component under the prompt point (or
// the largest one) is kept.
//
// The encoder of a ViT-B SAM takes seconds per image on a CPU: this backend is for offline runs
// (as in the paper), not the 20 ms exploration step.
#include <memory>
#include <string>

#include "engine/perception/segmenter.hpp"

namespace eta {

struct OnnxSamSettings {
  std::string encoder_path;  // or the single model
  std::string decoder_path;  // empty: single-model layout
  int input_size = 1024;     // longest side of the encoder input
  bool normalize = true;     // SAM's ImageNet mean/std in 0..255 units
  float mask_threshold = 0.0f;
  // Tensor names (the export contract's defaults). An empty name = "the model's first input".
  std::string image_input;
  std::string embeddings_input = "image_embeddings";
  std::string point_coords_input = "point_coords";
  std::string point_labels_input = "point_labels";
  std::string mask_input = "mask_input";
  std::string has_mask_input = "has_mask_input";
  std::string orig_size_input = "orig_im_size";
  std::string masks_output = "masks";
  std::string iou_output = "iou_predictions";  // empty: models without a score output
  // Single-model layout only: feed the point prompt (names above) as extra inputs.
  bool single_model_takes_points = false;
};

class OnnxSamSegmenter : public Segmenter {
 public:
  // Loads the model file(s). Error(kNotFound) for a missing file, Error(kParse) when OpenCV
  // cannot read it as ONNX (garbage, truncated, unsupported operators), naming the path.
  explicit OnnxSamSegmenter(OnnxSamSettings settings);
  ~OnnxSamSegmenter() override;
  OnnxSamSegmenter(const OnnxSamSegmenter&) = delete;
  OnnxSamSegmenter& operator=(const OnnxSamSegmenter&) = delete;

  // Error(kInvalid) for a frame without a CV_8UC3 RGB image; Error(kRuntime) when the network
  // fails to run or returns outputs of an unexpected shape.
  cv::Mat Segment(const Frame& frame) override;
  std::string name() const override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace eta
