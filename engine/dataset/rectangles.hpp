#pragma once
// Ground-truth grasp files of the two public grasp datasets, read and written.
//
// Cornell (pcdNNNNcpos.txt / pcdNNNNcneg.txt): four lines "x y" per rectangle, one corner per
// line, in the GG-CNN corner order (corners 0->1 along the closing axis). Rectangles with a NaN
// coordinate are skipped, as Cornell's own loaders do. Coordinates are kept as read (GG-CNN rounds
// them to integers when loading; the metric here works on the exact values).
//
// Jacquard (*_grasps.txt): one grasp per line "x;y;theta_deg;opening;jaw_size" in pixels of the
// 1024x1024 image, theta measured clockwise in the image; GG-CNN converts it to its own
// counter-clockwise angle as -theta, and so do we.
#include <filesystem>
#include <string_view>
#include <vector>

#include "engine/grasp/grasp.hpp"

namespace eta {

// `where` names the source in error messages (file name).
std::vector<GraspRectangle> ParseCornellRectangles(std::string_view text, std::string_view where);
std::vector<GraspRectangle> ReadCornellRectangles(const std::filesystem::path& path);
std::string FormatCornellRectangles(const std::vector<GraspRectangle>& rectangles);
void WriteCornellRectangles(const std::filesystem::path& path,
                            const std::vector<GraspRectangle>& rectangles);

struct JacquardGrasp {
  double x = 0.0;          // centre column, pixels
  double y = 0.0;          // centre row, pixels
  double theta_deg = 0.0;  // clockwise in the image, degrees
  double opening = 0.0;    // along the closing axis, pixels
  double jaw = 0.0;        // finger size, pixels
};

std::vector<JacquardGrasp> ParseJacquardGrasps(std::string_view text, std::string_view where);
std::vector<JacquardGrasp> ReadJacquardGrasps(const std::filesystem::path& path);
std::string FormatJacquardGrasps(const std::vector<JacquardGrasp>& grasps);
void WriteJacquardGrasps(const std::filesystem::path& path,
                         const std::vector<JacquardGrasp>& grasps);

ImageGrasp ToImageGrasp(const JacquardGrasp& grasp);
JacquardGrasp ToJacquardGrasp(const ImageGrasp& grasp);

}  // namespace eta
