#include "engine/dataset/images.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "engine/core/error.hpp"
#include "engine/core/files.hpp"
#include "engine/core/limits.hpp"

namespace eta {
namespace {

// Decodes from memory so a missing file, an unreadable one and a corrupt one are told apart
// (cv::imread returns an empty image for all three).
cv::Mat Decode(const std::filesystem::path& path, int flags) {
  const std::string bytes = ReadFile(path);
  if (bytes.empty()) Fail(ErrorKind::kParse, path.string(), "empty file, expected an image");
  const InputLimits limits = CurrentInputLimits();
  CheckImageHeader(bytes, path.string(), limits);  // before the decoder allocates the pixels
  cv::Mat image;
  try {
    image = cv::imdecode(
        cv::Mat(1, static_cast<int>(bytes.size()), CV_8UC1, const_cast<char*>(bytes.data())),
        flags);
  } catch (const cv::Exception& e) {
    Fail(ErrorKind::kParse, path.string(), std::string("cannot decode image: ") + e.what());
  }
  if (image.empty()) {
    Fail(ErrorKind::kParse, path.string(), "cannot decode image (truncated or not an image file)");
  }
  CheckImagePixels(static_cast<std::uint64_t>(image.cols), static_cast<std::uint64_t>(image.rows),
                   path.string(), limits);
  return image;
}

std::string Extension(const std::filesystem::path& path, const char* fallback) {
  std::string ext = path.extension().string();
  return ext.empty() ? std::string(fallback) : ext;
}

}  // namespace

cv::Mat ReadDepthImage(const std::filesystem::path& path) {
  const cv::Mat image = Decode(path, cv::IMREAD_UNCHANGED);
  if (image.channels() != 1) {
    Fail(ErrorKind::kParse, path.string(),
         "expected a single-channel depth image, got " + std::to_string(image.channels()) +
             " channels");
  }
  cv::Mat depth;
  switch (image.depth()) {
    case CV_32F:
      depth = image;
      break;
    case CV_64F:
      image.convertTo(depth, CV_32F);
      break;
    case CV_16U:
      image.convertTo(depth, CV_32F, 1e-3);
      break;  // millimetres -> metres
    default:
      Fail(ErrorKind::kParse, path.string(),
           "expected float32 (metres) or uint16 (millimetres) depth, got OpenCV depth " +
               std::to_string(image.depth()));
  }
  return depth;
}

void WriteDepthTiff(const std::filesystem::path& path, const cv::Mat& depth) {
  if (depth.empty() || depth.type() != CV_32FC1) {
    Fail(ErrorKind::kInvalid, path.string(), "depth to write must be a non-empty CV_32FC1 image");
  }
  std::vector<uchar> bytes;
  if (!cv::imencode(Extension(path, ".tiff"), depth, bytes)) {
    Fail(ErrorKind::kIo, path.string(), "OpenCV could not encode the depth image");
  }
  WriteFileAtomic(path,
                  std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

cv::Mat ReadRgbImage(const std::filesystem::path& path) {
  const cv::Mat image = Decode(path, cv::IMREAD_UNCHANGED);
  cv::Mat eight_bit = image;
  if (image.depth() == CV_16U) {
    image.convertTo(eight_bit, CV_8U, 1.0 / 257.0);
  } else if (image.depth() != CV_8U) {
    Fail(ErrorKind::kParse, path.string(), "expected an 8-bit (or 16-bit) colour image");
  }
  cv::Mat rgb;
  switch (eight_bit.channels()) {
    case 1:
      cv::cvtColor(eight_bit, rgb, cv::COLOR_GRAY2RGB);
      break;
    case 3:
      cv::cvtColor(eight_bit, rgb, cv::COLOR_BGR2RGB);
      break;
    case 4:
      cv::cvtColor(eight_bit, rgb, cv::COLOR_BGRA2RGB);
      break;
    default:
      Fail(ErrorKind::kParse, path.string(),
           "expected 1, 3 or 4 channels, got " + std::to_string(eight_bit.channels()));
  }
  return rgb;
}

void WriteRgbImage(const std::filesystem::path& path, const cv::Mat& rgb) {
  if (rgb.empty() || rgb.type() != CV_8UC3) {
    Fail(ErrorKind::kInvalid, path.string(), "colour image to write must be a non-empty CV_8UC3");
  }
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  std::vector<uchar> bytes;
  if (!cv::imencode(Extension(path, ".png"), bgr, bytes)) {
    Fail(ErrorKind::kIo, path.string(), "OpenCV could not encode the colour image");
  }
  WriteFileAtomic(path,
                  std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

}  // namespace eta
