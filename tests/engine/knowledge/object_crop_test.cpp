// The encoder's object-centred crop (docs/method.md §3): position, yaw and the table are removed
// before the network sees the first view; recognition figures from embeddings.
#include "engine/knowledge/object_crop.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "engine/core/error.hpp"
#include "engine/knowledge/encoder.hpp"
#include "engine/knowledge/recognition.hpp"

namespace eta {
namespace {

// A 640x480 view: a textured table and a two-coloured bar (red half, blue half) of 120 x 30 px
// centred at `centre`, turned by `degrees`. The mask is the bar.
struct View {
  cv::Mat rgb, mask;
};
View Bar(cv::Point2f centre, float degrees, int table_seed) {
  View v;
  v.rgb = cv::Mat(480, 640, CV_8UC3);
  cv::RNG rng(static_cast<uint64_t>(table_seed));
  rng.fill(v.rgb, cv::RNG::UNIFORM, cv::Scalar(60, 60, 60), cv::Scalar(200, 200, 200));
  v.mask = cv::Mat::zeros(480, 640, CV_8UC1);
  const float a = degrees * static_cast<float>(CV_PI) / 180.0f;
  const cv::Point2f along(std::cos(a), std::sin(a)), across(-std::sin(a), std::cos(a));
  for (int half = 0; half < 2; ++half) {
    const float from = half == 0 ? -60.0f : 0.0f, to = half == 0 ? 0.0f : 60.0f;
    std::vector<cv::Point> corners;
    for (const auto& [s, t] : {std::pair{from, -15.0f}, {to, -15.0f}, {to, 15.0f}, {from, 15.0f}}) {
      const cv::Point2f p = centre + s * along + t * across;
      corners.emplace_back(cvRound(p.x), cvRound(p.y));
    }
    cv::fillConvexPoly(v.rgb, corners,
                       half == 0 ? cv::Scalar(220, 30, 30) : cv::Scalar(30, 30, 220));
    cv::fillConvexPoly(v.mask, corners, cv::Scalar(255));
  }
  return v;
}

double MeanDifference(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat d;
  cv::absdiff(a, b, d);
  return cv::mean(d)[0] + cv::mean(d)[1] + cv::mean(d)[2];
}

TEST(ObjectCrop, CentresAndAlignsTheObjectAndDropsTheTable) {
  const View v = Bar({400, 180}, 35, 1);
  const ObjectCropGeometry g = MaskGeometry(v.mask);
  EXPECT_NEAR(g.centroid.x, 400, 1.0);
  EXPECT_NEAR(g.centroid.y, 180, 1.0);
  EXPECT_NEAR(g.axis_degrees, 35, 1.0);
  const cv::Mat crop = ObjectCentredCrop(v.rgb, v.mask, {288, 288}, {112, 112}, false);
  ASSERT_EQ(crop.size(), cv::Size(112, 112));
  // The object now lies along the crop's horizontal centre line; every corner is the grey.
  const cv::Vec3b grey(124, 116, 104);
  for (const cv::Point corner : {cv::Point(0, 0), cv::Point(111, 0), cv::Point(0, 111)})
    EXPECT_LE(cv::norm(crop.at<cv::Vec3b>(corner), grey, cv::NORM_INF), 1.0);
  cv::Mat object;
  cv::inRange(crop, cv::Scalar(123, 115, 103), cv::Scalar(125, 117, 105), object);
  cv::bitwise_not(object, object);
  const ObjectCropGeometry in_crop = MaskGeometry(object);
  EXPECT_NEAR(in_crop.centroid.x, 56, 1.5);
  EXPECT_NEAR(in_crop.centroid.y, 56, 1.5);
  EXPECT_NEAR(std::remainder(in_crop.axis_degrees, 180.0), 0.0, 3.0);
}

TEST(ObjectCrop, TheSameObjectPlacedAnewGivesTheSameCropUpToAHalfTurn) {
  const View a = Bar({320, 240}, 10, 1);
  const View b = Bar({280, 260}, 75, 2);   // moved, turned, another table
  const View c = Bar({300, 230}, 190, 3);  // the other way round
  const cv::Mat ca = ObjectCentredCrop(a.rgb, a.mask, {288, 288}, {112, 112}, false);
  const cv::Mat cb = ObjectCentredCrop(b.rgb, b.mask, {288, 288}, {112, 112}, false);
  const cv::Mat cc = ObjectCentredCrop(c.rgb, c.mask, {288, 288}, {112, 112}, false);
  const cv::Mat cc_turned = ObjectCentredCrop(c.rgb, c.mask, {288, 288}, {112, 112}, true);
  EXPECT_LT(MeanDifference(ca, cb), 6.0);
  // A half turn apart: the crop or its half turn matches (the encoder averages both).
  const double near = std::min(MeanDifference(ca, cc), MeanDifference(ca, cc_turned));
  const double far = std::max(MeanDifference(ca, cc), MeanDifference(ca, cc_turned));
  EXPECT_LT(near, 6.0);
  EXPECT_GT(far, 3 * near) << "the red and blue halves swap sides";
}

TEST(ObjectCrop, AnEmptyMaskGivesNoCropAndTheEncoderFallsBackToTheCentre) {
  const View v = Bar({320, 240}, 0, 1);
  EXPECT_TRUE(
      ObjectCentredCrop(v.rgb, cv::Mat::zeros(480, 640, CV_8UC1), {288, 288}, {112, 112}, false)
          .empty());
  EncoderConfig config;
  config.base_width = 4;
  config.input_size = 32;
  config.input = EncoderInput::kObject;
  const ImageEncoder encoder = ImageEncoder::Create(config, 0);
  EXPECT_EQ(encoder.InputsFor(v.rgb, v.mask).size(), 2u);
  EXPECT_EQ(encoder.InputsFor(v.rgb, cv::Mat::zeros(480, 640, CV_8UC1)).size(), 1u);
  EXPECT_EQ(encoder.InputsFor(v.rgb).size(), 1u);
  EXPECT_THROW(encoder.InputsFor(v.rgb, cv::Mat::zeros(10, 10, CV_8UC1)), Error);
  config.input = EncoderInput::kCentral;
  EXPECT_EQ(ImageEncoder::Create(config, 0).InputsFor(v.rgb, v.mask).size(), 1u);
}

TEST(ObjectCrop, TheEncodersObjectInputTravelsWithTheCheckpoint) {
  EncoderConfig config;
  config.base_width = 4;
  config.input_size = 32;
  config.input = EncoderInput::kObject;
  ImageEncoder encoder = ImageEncoder::Create(config, 3);
  const auto path = std::filesystem::temp_directory_path() / "eta_object_encoder_test.pt";
  encoder.Save(path);
  ImageEncoder loaded = ImageEncoder::Load(path);
  std::filesystem::remove(path);
  EXPECT_EQ(loaded.info().config.input, EncoderInput::kObject);
  const View v = Bar({300, 250}, 20, 4);
  EXPECT_EQ(loaded.Encode(v.rgb, v.mask), encoder.Encode(v.rgb, v.mask));
  EXPECT_THROW(ParseEncoderInput("centre", "test"), Error);
}

std::vector<float> Unit(float x, float y) { return {x, y}; }

TEST(Recognition, CountsRevisitsAndFalseMatchesAgainstTheThreshold) {
  // a, b, a', b': a' is close to a (cos 0.995); b is close to a (0.96) but another object of the
  // same category; b' is far from everything but b (cos 0.90).
  const float c = 0.995f, s = std::sqrt(1 - c * c);
  std::vector<RecognitionVisit> sequence = {
      {"a", "handle", Unit(1, 0)},
      {"b", "handle", Unit(0.96f, std::sqrt(1 - 0.96f * 0.96f))},
      {"a", "handle", Unit(c, -s)},
      {"b", "handle", {}}};
  // b' at 0.90 from b, further from a: angle(b) + acos(0.90).
  const double angle = std::acos(0.96) + std::acos(0.90);
  sequence[3].embedding =
      Unit(static_cast<float>(std::cos(angle)), static_cast<float>(std::sin(angle)));
  const auto curve = RecognitionCurve({sequence}, {0.85, 0.95, 0.99});
  ASSERT_EQ(curve.size(), 3u);
  // 0.85: a' recognised, b' recognised (0.90); b matched to a (false, same category).
  EXPECT_DOUBLE_EQ(curve[0].recognised, 1.0);
  EXPECT_DOUBLE_EQ(curve[0].false_match, 0.5);
  EXPECT_DOUBLE_EQ(curve[0].same_category, 0.5);
  // 0.95: a' only; b still matched to a at 0.96.
  EXPECT_DOUBLE_EQ(curve[1].recognised, 0.5);
  EXPECT_DOUBLE_EQ(curve[1].false_match, 0.5);
  // 0.99: a' only, no false match.
  EXPECT_DOUBLE_EQ(curve[2].recognised, 0.5);
  EXPECT_DOUBLE_EQ(curve[2].false_match, 0.0);
  EXPECT_DOUBLE_EQ(ChooseNoveltyThreshold(curve, 0.95, 0.9, 0.1), 0.99);
  EXPECT_DOUBLE_EQ(
      ChooseNoveltyThreshold({{0.95, 0.92, 0.05, 0}, {0.9, 1.0, 0.08, 0}}, 0.95, 0.9, 0.1),
      0.95);  // the preferred threshold is kept when it meets both targets
  EXPECT_THROW(RecognitionCurve({{sequence[0], sequence[1]}}, {0.9}), Error);  // no revisit
  EXPECT_EQ(ThresholdRange(0.9, 0.95, 0.01).size(), 6u);
}

}  // namespace
}  // namespace eta
