// The GUI drawn offscreen (EGL, no display): the headless screenshot path researchers use for
// regression tests. Checks the layout's regions hold what they should.
#include "ui/workbench.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <set>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "tests/support/golden.hpp"

namespace eta::ui {
namespace {

int DistinctColours(const cv::Mat& bgr) {
  std::set<int> colours;
  for (int r = 0; r < bgr.rows; r += 3) {
    for (int c = 0; c < bgr.cols; c += 3) {
      const cv::Vec3b p = bgr.at<cv::Vec3b>(r, c);
      colours.insert((p[0] >> 3) << 10 | (p[1] >> 3) << 5 | (p[2] >> 3));
    }
  }
  return static_cast<int>(colours.size());
}

TEST(WorkbenchScreenshot, DrawsControlsSceneAndCameraViews) {
  const auto catalogue = sim::ObjectCatalogue::Load(sim::DefaultCataloguePath());
  WorkbenchOptions options;
  options.scenario.object = "knife";
  const std::string shared = testing::SharedDir();
  if (!shared.empty()) {
    options.weights = shared + "/reference/ggcnn-cornell/ggcnn_epoch_23_cornell_statedict.pt";
    options.screenshot_steps = 2;
  }
  const auto path = std::filesystem::temp_directory_path() / "eta_gui_screenshot_test.png";
  RenderWorkbenchScreenshot(catalogue, options, path.string());
  const cv::Mat image = cv::imread(path.string(), cv::IMREAD_COLOR);
  ASSERT_EQ(image.cols, 1280);
  ASSERT_EQ(image.rows, 720);
  // Fixed layout at 1280x720: controls 281 px, camera column 320 px, status bar 26 px.
  const cv::Mat scene = image(cv::Rect(300, 40, 640, 600));
  const cv::Mat camera_rgb = image(cv::Rect(970, 62, 290, 210));
  EXPECT_GT(DistinctColours(scene), 40);  // table, arm, frusta (an empty panel has 1-3)
  EXPECT_GT(DistinctColours(camera_rgb), 30);  // a captured view (an empty panel has 1-3)
  if (!shared.empty()) {
    // After two loop steps the candidate rectangles are drawn on the camera view: saturated
    // red (dropped), green (kept) or yellow (best) pixels.
    cv::Mat hsv;
    cv::cvtColor(camera_rgb, hsv, cv::COLOR_BGR2HSV);
    cv::Mat saturated;
    cv::inRange(hsv, cv::Scalar(0, 150, 150), cv::Scalar(180, 255, 255), saturated);
    EXPECT_GT(cv::countNonZero(saturated), 50);
  }
  std::filesystem::remove(path);
}

TEST(WorkbenchScreenshot, MissingWeightsLeaveTheLoopUnavailableNotBroken) {
  const auto catalogue = sim::ObjectCatalogue::Load(sim::DefaultCataloguePath());
  WorkbenchOptions options;
  options.weights = "/nonexistent/weights.pt";
  options.screenshot_steps = 1;  // a step request without a loop is reported, not fatal
  const auto path = std::filesystem::temp_directory_path() / "eta_gui_noweights_test.png";
  EXPECT_NO_THROW(RenderWorkbenchScreenshot(catalogue, options, path.string()));
  EXPECT_TRUE(std::filesystem::exists(path));
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace eta::ui
