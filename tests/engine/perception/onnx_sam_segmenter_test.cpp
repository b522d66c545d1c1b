#include "engine/perception/onnx_sam_segmenter.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "engine/core/error.hpp"

namespace eta {
namespace {

// --- A minimal protobuf writer, enough to build tiny ONNX models for the tests. ---
class Proto {
 public:
  Proto& Int(int field, int64_t v) {
    Key(field, 0);
    Varint(static_cast<uint64_t>(v));
    return *this;
  }
  Proto& Bytes(int field, const std::string& s) {
    Key(field, 2);
    Varint(s.size());
    out_ += s;
    return *this;
  }
  Proto& Message(int field, const Proto& m) { return Bytes(field, m.out_); }
  Proto& Floats(int field, const std::vector<float>& values) {  // packed
    std::string raw(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(float));
    return Bytes(field, raw);
  }
  const std::string& str() const { return out_; }

 private:
  void Key(int field, int wire) { Varint(static_cast<uint64_t>(field) << 3 | wire); }
  void Varint(uint64_t v) {
    while (v >= 0x80) {
      out_.push_back(static_cast<char>((v & 0x7f) | 0x80));
      v >>= 7;
    }
    out_.push_back(static_cast<char>(v));
  }
  std::string out_;
};

Proto ValueInfo(const std::string& name, const std::vector<int64_t>& shape) {
  Proto dims;
  for (int64_t d : shape) dims.Message(1, Proto().Int(1, d));  // Dimension.dim_value
  Proto tensor_type;
  tensor_type.Int(1, 1).Message(2, dims);  // elem_type FLOAT, shape
  return Proto().Bytes(1, name).Message(2, Proto().Message(1, tensor_type));
}

Proto Initializer(const std::string& name, const std::vector<int64_t>& dims,
                  const std::vector<float>& values) {
  Proto t;
  for (int64_t d : dims) t.Int(1, d);
  t.Int(2, 1).Floats(4, values).Bytes(8, name);
  return t;
}

Proto Node(const std::string& op, const std::vector<std::string>& inputs,
           const std::vector<std::string>& outputs) {
  Proto n;
  for (const auto& i : inputs) n.Bytes(1, i);
  for (const auto& o : outputs) n.Bytes(2, o);
  n.Bytes(3, op + "_" + outputs.front()).Bytes(4, op);  // node names must be unique
  return n;
}

// AttributeProto of type INTS (7): name = 1, ints = 8, type = 20.
Proto IntsAttribute(const std::string& name, const std::vector<int64_t>& values) {
  Proto a;
  a.Bytes(1, name);
  for (int64_t v : values) a.Int(8, v);
  a.Int(20, 7);
  return a;
}

std::string Model(const Proto& graph) {
  return Proto()
      .Int(1, 7)  // ir_version
      .Bytes(2, "eta-test")
      .Message(7, graph)
      .Message(8, Proto().Bytes(1, "").Int(2, 11))  // opset 11
      .str();
}

std::filesystem::path WriteFile(const std::string& name, const std::string& bytes) {
  const auto path = std::filesystem::temp_directory_path() / ("eta_onnx_test_" + name);
  std::ofstream(path, std::ios::binary) << bytes;
  return path;
}

// 1x1 convolution picking the normalised red channel: logits > 0 where red > SAM's mean.
Proto RedChannelConv(const std::string& input, const std::string& output, int size) {
  Proto g;
  g.Message(
       1,
       Node("Conv", {input, "w", "b"}, {output}).Message(5, IntsAttribute("kernel_shape", {1, 1})))
      .Bytes(2, "red")
      .Message(5, Initializer("w", {1, 3, 1, 1}, {1.f, 0.f, 0.f}))
      .Message(5, Initializer("b", {1}, {0.f}))
      .Message(11, ValueInfo(input, {1, 3, size, size}))
      .Message(12, ValueInfo(output, {1, 1, size, size}));
  return g;
}

// A frame with a red object in the middle and a red speck in a corner (SAM-like fragments).
Frame RedObjectFrame(cv::Rect object) {
  Frame f;
  f.rgb = cv::Mat(480, 640, CV_8UC3, cv::Scalar(20, 90, 20));
  f.rgb(object).setTo(cv::Scalar(250, 30, 30));  // RGB order
  f.rgb(cv::Rect(10, 10, 40, 30)).setTo(cv::Scalar(250, 30, 30));
  return f;
}

double IoU(const cv::Mat& a, const cv::Mat& b) {
  return static_cast<double>(cv::countNonZero(a & b)) / cv::countNonZero(a | b);
}

TEST(OnnxSamSegmenter, MissingModelIsNotFound) {
  OnnxSamSettings s;
  s.encoder_path = "/nonexistent/sam_encoder.onnx";
  try {
    OnnxSamSegmenter seg(s);
    FAIL() << "loaded a missing file";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kNotFound);
    EXPECT_NE(std::string(e.what()).find("/nonexistent/sam_encoder.onnx"), std::string::npos);
  }
  EXPECT_THROW(OnnxSamSegmenter(OnnxSamSettings{}), Error);  // no path at all
  // A valid encoder with a missing decoder fails on the decoder, naming it.
  s.encoder_path = WriteFile("red.onnx", Model(RedChannelConv("image", "masks", 64))).string();
  s.decoder_path = "/nonexistent/decoder.onnx";
  try {
    OnnxSamSegmenter seg(s);
    FAIL() << "loaded a missing decoder";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kNotFound);
    EXPECT_NE(std::string(e.what()).find("decoder"), std::string::npos);
  }
}

TEST(OnnxSamSegmenter, GarbageFileIsAParseError) {
  OnnxSamSettings s;
  s.encoder_path = WriteFile("garbage.onnx", std::string(4096, '\x7f') + "not a model").string();
  try {
    OnnxSamSegmenter seg(s);
    FAIL() << "loaded garbage";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kParse) << e.what();
  }
  s.encoder_path = WriteFile("empty.onnx", "").string();
  EXPECT_THROW(OnnxSamSegmenter seg(s), Error);
  s.encoder_path = std::filesystem::temp_directory_path().string();  // a directory
  EXPECT_THROW(OnnxSamSegmenter seg(s), Error);
}

TEST(OnnxSamSegmenter, SingleModelPipelineRunsThroughOpenCvDnn) {
  // A real (tiny) ONNX model: exercises preprocessing (resize longest side, SAM normalisation,
  // padding), inference, un-padding, resizing back and the prompt-component selection.
  OnnxSamSettings s;
  s.encoder_path = WriteFile("red.onnx", Model(RedChannelConv("image", "masks", 64))).string();
  s.input_size = 64;
  s.iou_output.clear();
  OnnxSamSegmenter seg(s);
  EXPECT_EQ(seg.name(), "sam-onnx(eta_onnx_test_red.onnx)");
  const cv::Rect object(240, 180, 160, 120);
  const Frame frame = RedObjectFrame(object);
  const cv::Mat mask = seg.Segment(frame);
  ASSERT_EQ(mask.type(), CV_8UC1);
  ASSERT_EQ(mask.size(), frame.rgb.size());
  cv::Mat truth = cv::Mat::zeros(480, 640, CV_8UC1);
  truth(object).setTo(255);
  EXPECT_GT(IoU(mask, truth), 0.9);           // 10x down-sampled model, edges blur
  EXPECT_EQ(mask.at<uint8_t>(25, 30), 0);     // the corner speck is not the prompted object
  EXPECT_THROW(seg.Segment(Frame{}), Error);  // no RGB image
}

TEST(OnnxSamSegmenter, EncoderDecoderContract) {
  // Encoder: image -> "embeddings" (red channel, 64x64). Decoder: the SAM decoder's inputs;
  // this stand-in passes the embeddings through as mask logits for the padded square and echoes
  // the prompt inputs as extra outputs (OpenCV rejects graph inputs that nothing consumes), so
  // feeding every input with the contract's shapes is exercised.
  OnnxSamSettings s;
  s.input_size = 64;
  s.iou_output.clear();
  s.encoder_path = WriteFile("enc.onnx", Model(RedChannelConv("image", "embeddings", 64))).string();
  Proto decoder;
  decoder.Message(1, Node("Identity", {"image_embeddings"}, {"masks"}));
  for (const char* name :
       {"point_coords", "point_labels", "mask_input", "has_mask_input", "orig_im_size"}) {
    decoder.Message(1, Node("Identity", {name}, {std::string(name) + "_echo"}));
  }
  decoder.Bytes(2, "decoder")
      .Message(11, ValueInfo("image_embeddings", {1, 1, 64, 64}))
      .Message(11, ValueInfo("point_coords", {1, 2, 2}))
      .Message(11, ValueInfo("point_labels", {1, 2}))
      .Message(11, ValueInfo("mask_input", {1, 1, 256, 256}))
      .Message(11, ValueInfo("has_mask_input", {1}))
      .Message(11, ValueInfo("orig_im_size", {2}))
      .Message(12, ValueInfo("masks", {1, 1, 64, 64}))
      .Message(12, ValueInfo("point_coords_echo", {1, 2, 2}))
      .Message(12, ValueInfo("point_labels_echo", {1, 2}))
      .Message(12, ValueInfo("mask_input_echo", {1, 1, 256, 256}))
      .Message(12, ValueInfo("has_mask_input_echo", {1}))
      .Message(12, ValueInfo("orig_im_size_echo", {2}));
  s.decoder_path = WriteFile("dec.onnx", Model(decoder)).string();
  OnnxSamSegmenter seg(s);
  const cv::Rect object(250, 190, 140, 100);
  const cv::Mat mask = seg.Segment(RedObjectFrame(object));
  cv::Mat truth = cv::Mat::zeros(480, 640, CV_8UC1);
  truth(object).setTo(255);
  EXPECT_GT(IoU(mask, truth), 0.9);
}

}  // namespace
}  // namespace eta
