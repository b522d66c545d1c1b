#pragma once
// Grasp representations (docs/method.md §1), in the GG-CNN reference convention so that rectangles,
// angles and files agree with the published code:
// - image coordinates are (x = column, y = row from the top), pixel centres at integers;
// - `angle` is in [-pi/2, pi/2), measured counter-clockwise as seen in the image (row axis
//   flipped), so the closing axis direction is (cos a, -sin a) in (x, y);
// - `width` is the opening along the closing axis (GG-CNN's "length"), `jaw` the finger size
//   across it (GG-CNN's "width", w/2 unless a dataset gives it).
#include <Eigen/Core>
#include <array>
#include <optional>

#include "engine/geometry/camera.hpp"

namespace eta {

struct ImageGrasp {
  double x = 0.0;        // centre column, pixels
  double y = 0.0;        // centre row, pixels
  double width = 0.0;    // opening along the closing axis, pixels
  double angle = 0.0;    // radians, [-pi/2, pi/2)
  double quality = 0.0;  // [0, 1]
  double jaw = 0.0;      // finger size across the closing axis, pixels; <= 0 means width / 2

  double JawSize() const { return jaw > 0.0 ? jaw : width / 2.0; }
  Eigen::Vector2d centre() const { return {x, y}; }
};

// Four corners in GG-CNN order: corners[0]->[1] runs along the closing axis (length = width),
// corners[1]->[2] across it (jaw). Corners 0 and 1 are the two finger ends on one side.
struct GraspRectangle {
  std::array<Eigen::Vector2d, 4> corners;

  Eigen::Vector2d centre() const;
  double angle() const;   // of the closing axis, [-pi/2, pi/2), same convention as ImageGrasp
  double length() const;  // |c1 - c0|, the opening
  double jaw() const;     // |c2 - c1|
};

// Wraps any angle into [-pi/2, pi/2) (grasp angles are pi-periodic).
double WrapGraspAngle(double angle);
// Smallest difference between two pi-periodic angles, in [0, pi/2].
double GraspAngleDistance(double a, double b);

GraspRectangle ToRectangle(const ImageGrasp& grasp);
ImageGrasp FromRectangle(const GraspRectangle& rectangle, double quality = 1.0);

// A grasp in the camera frame (docs/method.md §1): centre de-projected from depth, approach along
// the optical axis, rotated by `angle` about it, metric opening = width * z / fx.
struct CameraGrasp {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  // camera frame, metres
  Eigen::Vector3d approach = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d closing_axis = Eigen::Vector3d::UnitX();  // unit, camera frame
  double angle = 0.0;
  double metric_width = 0.0;  // metres
  double quality = 0.0;
};

// Empty when the depth at the centre is not a finite positive number.
std::optional<CameraGrasp> ToCameraGrasp(const ImageGrasp& grasp, double depth_m,
                                         const Intrinsics& intrinsics);

}  // namespace eta
