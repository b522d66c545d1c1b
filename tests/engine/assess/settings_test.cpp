#include "engine/assess/settings.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "engine/core/error.hpp"

namespace eta {
namespace {

TEST(AssessSettings, PaperDefaults) {
  const AssessSettings s;
  EXPECT_DOUBLE_EQ(s.quality.lambda1, 90.0);
  EXPECT_DOUBLE_EQ(s.quality.lambda2, 122.0);
  EXPECT_DOUBLE_EQ(s.quality.epsilon, 4.0);
  EXPECT_DOUBLE_EQ(s.embodied.gripper_max_opening_m, 0.085);
  EXPECT_DOUBLE_EQ(s.embodied.width_min_m(), 0.0085);
  EXPECT_DOUBLE_EQ(s.embodied.width_max_m(), 0.02125);
  EXPECT_LT(s.embodied.camera_min_range_m, s.embodied.camera_max_range_m);
  EXPECT_NO_THROW(s.Validate());
}

TEST(AssessSettings, JsonRoundTrip) {
  AssessSettings s;
  s.embodied.gripper_max_opening_m = 0.140;
  s.embodied.camera_max_range_m = 1.2;
  s.embodied.check_reachability = false;
  s.quality.epsilon = 5.0;
  s.quality.hull_source = HullSource::kAllPoints;
  s.quality.depth_window_px = 2;
  const nlohmann::json j = ToJson(s);
  EXPECT_EQ(j.at("quality").at("hull_source"), "all_points");
  const AssessSettings back = AssessSettingsFromJson(nlohmann::json::parse(j.dump()));
  EXPECT_DOUBLE_EQ(back.embodied.gripper_max_opening_m, 0.140);
  EXPECT_DOUBLE_EQ(back.embodied.camera_max_range_m, 1.2);
  EXPECT_FALSE(back.embodied.check_reachability);
  EXPECT_DOUBLE_EQ(back.quality.epsilon, 5.0);
  EXPECT_EQ(back.quality.hull_source, HullSource::kAllPoints);
  EXPECT_EQ(back.quality.depth_window_px, 2);
  // Missing sections and keys keep the defaults.
  EXPECT_DOUBLE_EQ(AssessSettingsFromJson(nlohmann::json::object()).quality.lambda1, 90.0);
  EXPECT_DOUBLE_EQ(AssessSettingsFromJson({{"quality", {{"epsilon", 3.0}}}}).quality.lambda2,
                   122.0);
}

TEST(AssessSettings, BadJsonNamesTheField) {
  auto expect = [](const nlohmann::json& j, ErrorKind kind, const std::string& field) {
    try {
      AssessSettingsFromJson(j);
      ADD_FAILURE() << "accepted " << j.dump();
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), kind) << e.what();
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  expect({{"quality", {{"lambda1", "ninety"}}}}, ErrorKind::kParse, "assess.quality.lambda1");
  expect({{"embodied", 3}}, ErrorKind::kParse, "assess.embodied");
  expect({{"embodied", {{"gripper_max_opening_m", -0.1}}}}, ErrorKind::kInvalid,
         "gripper_max_opening_m");
  expect({{"embodied", {{"camera_min_range_m", 2.0}}}}, ErrorKind::kInvalid, "camera_min_range_m");
  expect({{"quality", {{"min_centroid_distance_px", 0.0}}}}, ErrorKind::kInvalid,
         "min_centroid_distance_px");
  expect({{"quality", {{"hull_source", "bbox"}}}}, ErrorKind::kInvalid, "hull_source");
  expect(nlohmann::json::array(), ErrorKind::kParse, "assess");
}

}  // namespace
}  // namespace eta
