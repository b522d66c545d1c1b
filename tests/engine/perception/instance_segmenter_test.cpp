#include "engine/perception/instance_segmenter.hpp"

#include <gtest/gtest.h>

#include "engine/core/error.hpp"

namespace eta {
namespace {

Frame FrameWithIds() {
  Frame f;
  f.instance_ids = cv::Mat::zeros(480, 640, CV_32SC1);
  f.instance_ids(cv::Rect(0, 400, 640, 80)).setTo(1);   // table strip: 51200 px
  f.instance_ids(cv::Rect(300, 200, 40, 30)).setTo(7);  // object: 1200 px
  f.instance_ids(cv::Rect(10, 10, 20, 20)).setTo(9);    // another object: 400 px
  return f;
}

TEST(InstanceMaskSegmenter, GivenIdGivesExactlyItsPixels) {
  InstanceMaskSegmenter seg(7);
  const cv::Mat mask = seg.Segment(FrameWithIds());
  ASSERT_EQ(mask.type(), CV_8UC1);
  ASSERT_EQ(mask.size(), cv::Size(640, 480));
  EXPECT_EQ(cv::countNonZero(mask), 1200);
  EXPECT_EQ(mask.at<uint8_t>(215, 320), 255);
  EXPECT_EQ(mask.at<uint8_t>(20, 20), 0);
  EXPECT_EQ(seg.name(), "instance-ids");
}

TEST(InstanceMaskSegmenter, LargestNonBackgroundIdUnlessIgnored) {
  EXPECT_EQ(cv::countNonZero(InstanceMaskSegmenter().Segment(FrameWithIds())), 51200);
  InstanceMaskSegmenter skip_table(std::nullopt, {1});
  const cv::Mat mask = skip_table.Segment(FrameWithIds());
  EXPECT_EQ(cv::countNonZero(mask), 1200);
  EXPECT_EQ(mask.at<uint8_t>(215, 320), 255);
}

TEST(InstanceMaskSegmenter, InvisibleObjectGivesEmptyMask) {
  EXPECT_EQ(cv::countNonZero(InstanceMaskSegmenter(42).Segment(FrameWithIds())), 0);
  Frame background;
  background.instance_ids = cv::Mat::zeros(48, 64, CV_32SC1);
  EXPECT_EQ(cv::countNonZero(InstanceMaskSegmenter().Segment(background)), 0);
}

TEST(InstanceMaskSegmenter, FramesWithoutIdsAreErrors) {
  InstanceMaskSegmenter seg;
  Frame real_camera;
  real_camera.depth = cv::Mat::ones(480, 640, CV_32FC1);
  try {
    seg.Segment(real_camera);
    FAIL() << "accepted a frame without instance ids";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kInvalid);
    EXPECT_NE(std::string(e.what()).find("instance ids"), std::string::npos);
  }
  Frame wrong_type;
  wrong_type.instance_ids = cv::Mat::zeros(480, 640, CV_16UC1);
  EXPECT_THROW(seg.Segment(wrong_type), Error);
}

}  // namespace
}  // namespace eta
