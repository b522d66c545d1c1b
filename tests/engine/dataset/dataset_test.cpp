#include "engine/dataset/dataset.hpp"

#include <gtest/gtest.h>
#include <unistd.h>
#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>

#include "engine/core/error.hpp"
#include "engine/core/files.hpp"
#include "engine/dataset/images.hpp"
#include "engine/dataset/rectangles.hpp"

namespace eta {
namespace {

namespace fs = std::filesystem;

class TempDir {
 public:
  TempDir() {
    path_ = fs::temp_directory_path() /
            ("eta_dataset_test_" + std::to_string(::getpid()) + "_" + std::to_string(counter_++));
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() { fs::remove_all(path_); }
  const fs::path& path() const { return path_; }

 private:
  static inline int counter_ = 0;
  fs::path path_;
};

void WriteText(const fs::path& path, const std::string& text) { WriteFileAtomic(path, text); }

// Runs `f`, expects an eta::Error of `kind` whose message contains every `parts`.
template <typename F>
void ExpectError(F&& f, ErrorKind kind, std::initializer_list<std::string> parts) {
  try {
    f();
    FAIL() << "expected an eta::Error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), kind) << e.what();
    for (const auto& part : parts)
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
  }
}

TEST(Cornell, ParsesRectanglesAndSkipsNaN) {
  const std::string text =
      "253 319.7\n309 324\n307 350\n251 345.7\n"
      "NaN 12\n1 2\n3 4\n5 6\n"
      "10 10\n20 10\n20 15\n10 15\n";
  const auto rectangles = ParseCornellRectangles(text, "pcd0100cpos.txt");
  ASSERT_EQ(rectangles.size(), 2u);
  EXPECT_DOUBLE_EQ(rectangles[0].corners[0].x(), 253);
  EXPECT_DOUBLE_EQ(rectangles[0].corners[0].y(), 319.7);
  EXPECT_DOUBLE_EQ(rectangles[1].corners[2].x(), 20);
  EXPECT_DOUBLE_EQ(rectangles[1].length(), 10);
  EXPECT_DOUBLE_EQ(rectangles[1].jaw(), 5);
}

TEST(Cornell, AcceptsCrlfAndTrailingBlankLines) {
  const auto rectangles = ParseCornellRectangles("1 2\r\n3 4\r\n5 6\r\n7 8\r\n\r\n\n", "f");
  ASSERT_EQ(rectangles.size(), 1u);
  EXPECT_DOUBLE_EQ(rectangles[0].corners[3].y(), 8);
}

TEST(Cornell, TruncatedFileNamesFileAndLine) {
  ExpectError([] { ParseCornellRectangles("1 2\n3 4\n5 6\n7 8\n9 10\n", "pcd0101cpos.txt"); },
              ErrorKind::kParse, {"pcd0101cpos.txt:5", "truncated"});
}

TEST(Cornell, MalformedLineNamesFileAndLine) {
  ExpectError([] { ParseCornellRectangles("1 2\n3 abc\n5 6\n7 8\n", "pcd0102cpos.txt"); },
              ErrorKind::kParse, {"pcd0102cpos.txt:2", "3 abc"});
  ExpectError([] { ParseCornellRectangles("1 2 3\n3 4\n5 6\n7 8\n", "x.txt"); }, ErrorKind::kParse,
              {"x.txt:1"});
}

TEST(Cornell, WriteReadRoundTripIsExact) {
  TempDir dir;
  std::vector<GraspRectangle> rectangles(2);
  for (int k = 0; k < 4; ++k) {
    rectangles[0].corners[k] = Eigen::Vector2d(100.1 + k * 0.3333333333333, 50.0 / 3.0 + k);
    rectangles[1].corners[k] = Eigen::Vector2d(-k, 1e-7 * k);
  }
  const fs::path path = dir.path() / "pcd0001cpos.txt";
  WriteCornellRectangles(path, rectangles);
  const auto back = ReadCornellRectangles(path);
  ASSERT_EQ(back.size(), 2u);
  for (int r = 0; r < 2; ++r) {
    for (int k = 0; k < 4; ++k) EXPECT_EQ(back[r].corners[k], rectangles[r].corners[k]);
  }
  ExpectError([&] { ReadCornellRectangles(dir.path() / "missing.txt"); }, ErrorKind::kNotFound,
              {"missing.txt"});
}

TEST(Jacquard, ParsesAndConvertsAngleLikeGgcnn) {
  const auto grasps =
      ParseJacquardGrasps("553.0;418.0;30.0;41.0;20.0\n10;20;-90;5;2\n", "a_grasps.txt");
  ASSERT_EQ(grasps.size(), 2u);
  EXPECT_DOUBLE_EQ(grasps[0].x, 553);
  EXPECT_DOUBLE_EQ(grasps[0].jaw, 20);
  // GG-CNN: Grasp(center=(y, x), angle=-theta, length=opening, width=jaw).
  const ImageGrasp g = ToImageGrasp(grasps[0]);
  EXPECT_NEAR(g.angle, -30.0 * std::numbers::pi / 180.0, 1e-12);
  EXPECT_DOUBLE_EQ(g.width, 41);
  EXPECT_DOUBLE_EQ(g.JawSize(), 20);
  const JacquardGrasp back = ToJacquardGrasp(g);
  EXPECT_NEAR(back.theta_deg, 30.0, 1e-9);
  // -90 degrees in Jacquard is +90, which wraps to -90 (the same grasp, pi-periodic).
  EXPECT_NEAR(GraspAngleDistance(ToImageGrasp(grasps[1]).angle, std::numbers::pi / 2), 0.0, 1e-12);
}

TEST(Jacquard, MalformedLineNamesFileAndLine) {
  ExpectError([] { ParseJacquardGrasps("1;2;3;4;5\n1;2;3;4\n", "b_grasps.txt"); },
              ErrorKind::kParse, {"b_grasps.txt:2"});
  ExpectError([] { ParseJacquardGrasps("1;2;x;4;5\n", "c_grasps.txt"); }, ErrorKind::kParse,
              {"c_grasps.txt:1"});
  ExpectError([] { ParseJacquardGrasps("1;2;3;-4;5\n", "d_grasps.txt"); }, ErrorKind::kInvalid,
              {"d_grasps.txt:1"});
}

TEST(Jacquard, WriteReadRoundTrip) {
  TempDir dir;
  const std::vector<JacquardGrasp> grasps = {{1.5, 2.25, -33.3, 40, 20}, {1000, 0, 90, 0, 0}};
  WriteJacquardGrasps(dir.path() / "x_grasps.txt", grasps);
  const auto back = ReadJacquardGrasps(dir.path() / "x_grasps.txt");
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[0].theta_deg, -33.3);
  EXPECT_EQ(back[1].x, 1000);
}

TEST(Images, DepthTiffRoundTripAndErrors) {
  TempDir dir;
  cv::Mat depth(48, 64, CV_32FC1);
  cv::randu(depth, 0.3, 1.2);
  depth.at<float>(3, 4) = std::nanf("");
  const fs::path path = dir.path() / "pcd0001d.tiff";
  WriteDepthTiff(path, depth);
  cv::Mat back = ReadDepthImage(path);
  ASSERT_EQ(back.type(), CV_32FC1);
  ASSERT_EQ(back.size(), depth.size());
  EXPECT_TRUE(std::isnan(back.at<float>(3, 4)));
  back.at<float>(3, 4) = depth.at<float>(3, 4) = 0.0f;
  EXPECT_EQ(cv::norm(back, depth, cv::NORM_INF), 0.0);

  // Truncated TIFF: the header survives, the strips do not.
  const std::string bytes = ReadFile(path);
  const fs::path truncated = dir.path() / "truncated.tiff";
  WriteFileAtomic(truncated, bytes.substr(0, bytes.size() / 3));
  ExpectError([&] { ReadDepthImage(truncated); }, ErrorKind::kParse, {"truncated.tiff"});
  WriteFileAtomic(dir.path() / "garbage.tiff", "not an image at all");
  ExpectError([&] { ReadDepthImage(dir.path() / "garbage.tiff"); }, ErrorKind::kParse,
              {"garbage.tiff"});
  ExpectError([&] { ReadDepthImage(dir.path() / "none.tiff"); }, ErrorKind::kNotFound,
              {"none.tiff"});

  // A colour image is not depth: wrong channel count.
  cv::Mat colour(10, 10, CV_8UC3, cv::Scalar(1, 2, 3));
  WriteRgbImage(dir.path() / "colour.png", colour);
  ExpectError([&] { ReadDepthImage(dir.path() / "colour.png"); }, ErrorKind::kParse,
              {"colour.png", "channel"});

  // 16-bit PNG depth is millimetres.
  cv::Mat millimetres(5, 5, CV_16UC1, cv::Scalar(1234));
  cv::imwrite((dir.path() / "mm.png").string(), millimetres);
  EXPECT_NEAR(ReadDepthImage(dir.path() / "mm.png").at<float>(2, 2), 1.234f, 1e-6);
}

TEST(Images, RgbIsReadInRgbOrder) {
  TempDir dir;
  cv::Mat rgb(4, 4, CV_8UC3, cv::Scalar(200, 100, 50));  // R=200, G=100, B=50
  WriteRgbImage(dir.path() / "x.png", rgb);
  const cv::Mat back = ReadRgbImage(dir.path() / "x.png");
  EXPECT_EQ(back.at<cv::Vec3b>(1, 1), cv::Vec3b(200, 100, 50));
  // On disk (OpenCV BGR) the first channel is blue.
  EXPECT_EQ(cv::imread((dir.path() / "x.png").string()).at<cv::Vec3b>(1, 1),
            cv::Vec3b(50, 100, 200));
}

TEST(Dataset, OpensCornellLayoutSorted) {
  TempDir dir;
  for (const char* id : {"0102", "0100"}) {
    const fs::path folder = dir.path() / "01";
    fs::create_directories(folder);
    WriteText(folder / (std::string("pcd") + id + "cpos.txt"), "10 10\n20 10\n20 15\n10 15\n");
    WriteDepthTiff(folder / (std::string("pcd") + id + "d.tiff"),
                   cv::Mat(8, 8, CV_32FC1, cv::Scalar(0.5)));
    WriteRgbImage(folder / (std::string("pcd") + id + "r.png"),
                  cv::Mat(8, 8, CV_8UC3, cv::Scalar(1, 2, 3)));
  }
  const GraspDataset dataset = GraspDataset::Open(dir.path());
  EXPECT_EQ(dataset.layout(), DatasetLayout::kCornell);
  ASSERT_EQ(dataset.size(), 2u);
  EXPECT_EQ(dataset.entries()[0].name, "pcd0100");
  const DatasetSample sample = dataset.Load(1, true);
  EXPECT_EQ(sample.name, "pcd0102");
  EXPECT_EQ(sample.rectangles.size(), 1u);
  EXPECT_EQ(sample.rgb.type(), CV_8UC3);
  EXPECT_FLOAT_EQ(sample.depth.at<float>(2, 2), 0.5f);
  ExpectError([&] { dataset.Load(2, false); }, ErrorKind::kInvalid, {"out of range"});

  const GraspDataset second = dataset.Subset(1, 2);
  ASSERT_EQ(second.size(), 1u);
  EXPECT_EQ(second.Load(0, false).name, "pcd0102");
  EXPECT_EQ(second.layout(), DatasetLayout::kCornell);
  ExpectError([&] { dataset.Subset(1, 1); }, ErrorKind::kInvalid, {"empty"});
  ExpectError([&] { dataset.Subset(0, 3); }, ErrorKind::kInvalid, {"beyond the 2 samples"});
}

TEST(Dataset, OpensJacquardLayout) {
  TempDir dir;
  const fs::path folder = dir.path() / "a" / "b";
  fs::create_directories(folder);
  WriteText(folder / "0_abc_grasps.txt", "50;40;0;20;10\n");
  WriteDepthTiff(folder / "0_abc_perfect_depth.tiff", cv::Mat(100, 100, CV_32FC1, cv::Scalar(1.0)));
  const GraspDataset dataset = GraspDataset::Open(dir.path());
  EXPECT_EQ(dataset.layout(), DatasetLayout::kJacquard);
  ASSERT_EQ(dataset.size(), 1u);
  EXPECT_EQ(dataset.entries()[0].rgb.filename(), "0_abc_RGB.png");
  const DatasetSample sample = dataset.Load(0, false);
  ASSERT_EQ(sample.rectangles.size(), 1u);
  EXPECT_NEAR(sample.rectangles[0].centre().x(), 50, 1e-12);
  EXPECT_NEAR(sample.rectangles[0].length(), 20, 1e-12);
  ExpectError([&] { dataset.Load(0, true); }, ErrorKind::kNotFound, {"0_abc_RGB.png"});
}

TEST(Dataset, ErrorsForEmptyFolderAndMissingDepth) {
  TempDir dir;
  ExpectError([&] { GraspDataset::Open(dir.path()); }, ErrorKind::kNotFound, {"no grasp files"});
  ExpectError([&] { GraspDataset::Open(dir.path() / "nope"); }, ErrorKind::kNotFound, {"nope"});
  WriteText(dir.path() / "pcd0005cpos.txt", "1 1\n2 1\n2 2\n1 2\n");
  ExpectError([&] { GraspDataset::Open(dir.path()); }, ErrorKind::kNotFound, {"pcd0005d.tiff"});
}

}  // namespace
}  // namespace eta
