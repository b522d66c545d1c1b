// Model-free segmentation on two real Cornell RGB-D images (skips without /work/shared).
// Cornell's depth is not camera z (see depth_plane_segmenter.hpp), so the default "auto" model
// falls back to the quadric surface; the default D435 intrinsics are used as they are.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <ostream>

#include "engine/perception/depth_plane_segmenter.hpp"
#include "engine/perception/hull.hpp"

namespace eta {
namespace {

struct CornellCase {
  const char* name;
  cv::Rect object;  // hand-located in the RGB image (the remote / the glasses case)
};

void PrintTo(const CornellCase& c, std::ostream* os) { *os << c.name; }

class CornellSegmentation : public ::testing::TestWithParam<CornellCase> {};

TEST_P(CornellSegmentation, MaskCoversTheObjectOnly) {
  const char* shared = std::getenv("ETA_SHARED_DIR");
  if (shared == nullptr) GTEST_SKIP() << "ETA_SHARED_DIR not set";
  const std::filesystem::path dir = std::filesystem::path(shared) / "reference" / "cornell";
  const std::filesystem::path depth_path = dir / (std::string(GetParam().name) + "d.tiff");
  if (!std::filesystem::exists(depth_path)) GTEST_SKIP() << depth_path << " missing";

  Frame frame;
  frame.depth = cv::imread(depth_path.string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(frame.depth.type(), CV_32FC1);
  DepthPlaneSegmenter seg;
  const cv::Mat mask = seg.Segment(frame);
  cv::imwrite("/tmp/eta_cornell_" + std::string(GetParam().name) + "_mask.png", mask);

  const cv::Rect truth = GetParam().object;
  const ObjectHull hull = ComputeObjectHull(mask);
  ASSERT_FALSE(hull.empty());
  const double area = cv::countNonZero(mask);
  // Sane area: most of the object's box, nothing like the table or the wall.
  EXPECT_GT(area, 0.5 * truth.area());
  EXPECT_LT(area, 1.2 * truth.area());
  // Compact: one blob, nearly convex.
  EXPECT_EQ(hull.components, 1);
  EXPECT_GT(hull.mask_area_px / hull.hull_area_px, 0.9);
  // Inside the object's box (a few pixels of slack for depth/RGB registration) ...
  const cv::Rect box = cv::boundingRect(mask);
  const cv::Rect slack(truth.x - 6, truth.y - 6, truth.width + 12, truth.height + 12);
  EXPECT_EQ((box & slack), box) << "mask box " << box << " object " << truth;
  // ... with the centroid near the object's centre, in the central image region.
  const Eigen::Vector2d centre(truth.x + truth.width / 2.0, truth.y + truth.height / 2.0);
  EXPECT_LT((hull.centroid - centre).norm(), 12.0) << hull.centroid.transpose();
  EXPECT_LT((hull.centroid - Eigen::Vector2d(320, 240)).norm(), 120.0);
  EXPECT_EQ(seg.last_surface()->model, SurfaceModel::kQuadric);
}

INSTANTIATE_TEST_SUITE_P(Reference, CornellSegmentation,
                         ::testing::Values(CornellCase{"pcd0100", cv::Rect(263, 253, 43, 108)},
                                           CornellCase{"pcd0101", cv::Rect(215, 275, 116, 38)}),
                         [](const auto& info) { return std::string(info.param.name); });

}  // namespace
}  // namespace eta
