#include "engine/perception/depth_plane_segmenter.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <string>
#include <vector>

#include "engine/core/error.hpp"

namespace eta {
namespace {

// A surface must explain at least this share of the valid samples to count as "the table".
constexpr double kMinSurfaceInlierFraction = 0.15;

// One strided depth sample: (normalised ray x, ray y, depth reading).
using Sample = Eigen::Vector3d;
Eigen::Vector3d Point(const Sample& s) { return {s.z() * s.x(), s.z() * s.y(), s.z()}; }

Eigen::Matrix<double, 6, 1> QuadricFeatures(double x, double y) {
  Eigen::Matrix<double, 6, 1> f;
  f << 1.0, x, y, x * x, x * y, y * y;
  return f;
}

template <typename T>
void ReadField(const nlohmann::json& json, const char* key, T& out) {
  const auto it = json.find(key);
  if (it == json.end()) return;
  try {
    out = it->get<T>();
  } catch (const nlohmann::json::exception&) {
    Fail(ErrorKind::kParse, std::string("depth_plane.") + key,
         std::string("expected a ") +
             (std::is_same_v<T, bool>          ? "boolean"
              : std::is_same_v<T, std::string> ? "string"
              : std::is_integral_v<T>          ? "integer"
                                               : "number") +
             ", got " + it->dump());
  }
}

void Require(bool ok, const char* field, const char* what) {
  if (!ok) Fail(ErrorKind::kInvalid, std::string("depth_plane.") + field, what);
}

// Index in [0, n) from one draw (multiply-shift), identical on every standard library.
size_t DrawIndex(std::mt19937_64& rng, size_t n) {
  return static_cast<size_t>((static_cast<unsigned __int128>(rng()) * n) >> 64);
}

// Least-squares plane through the samples' points (smallest-eigenvalue direction).
bool FitPlane(const std::vector<const Sample*>& samples, Eigen::Vector3d& normal, double& offset) {
  if (samples.size() < 3) return false;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const Sample* s : samples) mean += Point(*s);
  mean /= static_cast<double>(samples.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const Sample* s : samples) {
    const Eigen::Vector3d d = Point(*s) - mean;
    cov += d * d.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(cov);
  if (solver.info() != Eigen::Success) return false;
  normal = solver.eigenvectors().col(0).normalized();
  offset = -normal.dot(mean);
  return normal.allFinite() && std::isfinite(offset);
}

// Least-squares quadric depth surface (normal equations; 6 unknowns).
bool FitQuadric(const std::vector<const Sample*>& samples, Eigen::Matrix<double, 6, 1>& c) {
  if (samples.size() < 6) return false;
  Eigen::Matrix<double, 6, 6> ata = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 1> atb = Eigen::Matrix<double, 6, 1>::Zero();
  for (const Sample* s : samples) {
    const auto f = QuadricFeatures(s->x(), s->y());
    ata += f * f.transpose();
    atb += f * s->z();
  }
  const Eigen::LDLT<Eigen::Matrix<double, 6, 6>> ldlt(ata);
  if (ldlt.info() != Eigen::Success) return false;
  c = ldlt.solve(atb);
  return c.allFinite();
}

double Residual(const SurfaceFit& fit, const Sample& s) {
  if (fit.model == SurfaceModel::kPlane) return std::abs(fit.normal.dot(Point(s)) + fit.offset);
  return std::abs(QuadricFeatures(s.x(), s.y()).dot(fit.quadric) - s.z());
}

// RANSAC over the samples for one model, then two least-squares refits on all inliers.
// Hypotheses are scored on a fixed random subset with precomputed features, and the loop stops
// early once an all-inlier minimal sample has been drawn with 99.9 % probability.
std::optional<SurfaceFit> FitSurface(SurfaceModel model, const std::vector<Sample>& samples,
                                     const DepthPlaneSettings& settings, std::mt19937_64& rng) {
  const size_t n = samples.size();
  const size_t eval_count = std::min<size_t>(settings.ransac_eval_points, n);
  const bool is_plane = model == SurfaceModel::kPlane;
  // Plane: (px, py, pz, 1); quadric: the 6 features and the depth.
  std::vector<Eigen::Matrix<double, 7, 1>> eval(eval_count);
  for (size_t i = 0; i < eval_count; ++i) {
    const Sample& s = samples[DrawIndex(rng, n)];
    if (is_plane) {
      eval[i] << Point(s), 1.0, 0.0, 0.0, 0.0;
    } else {
      eval[i] << QuadricFeatures(s.x(), s.y()), s.z();
    }
  }

  SurfaceFit best;
  best.model = model;
  int best_count = -1;
  const int sample_size = is_plane ? 3 : 6;
  const int max_iterations = is_plane ? settings.ransac_iterations : settings.quadric_iterations;
  int needed = max_iterations;
  for (int it = 0; it < std::min(needed, max_iterations); ++it) {
    Eigen::Matrix<double, 7, 1> h;  // residual = |h . e| on the precomputed rows above
    if (is_plane) {
      const Eigen::Vector3d a = Point(samples[DrawIndex(rng, n)]);
      const Eigen::Vector3d b = Point(samples[DrawIndex(rng, n)]);
      const Eigen::Vector3d c = Point(samples[DrawIndex(rng, n)]);
      Eigen::Vector3d normal = (b - a).cross(c - a);
      const double norm = normal.norm();
      if (!(norm > 1e-9)) continue;  // collinear or repeated points
      normal /= norm;
      h << normal, -normal.dot(a), 0.0, 0.0, 0.0;
    } else {
      Eigen::Matrix<double, 6, 6> a;
      Eigen::Matrix<double, 6, 1> b;
      for (int r = 0; r < 6; ++r) {
        const Sample& s = samples[DrawIndex(rng, n)];
        a.row(r) = QuadricFeatures(s.x(), s.y()).transpose();
        b[r] = s.z();
      }
      const Eigen::ColPivHouseholderQR<Eigen::Matrix<double, 6, 6>> qr(a);
      if (qr.rank() < 6) continue;
      const Eigen::Matrix<double, 6, 1> coefficients = qr.solve(b);
      if (!coefficients.allFinite()) continue;
      h << coefficients, -1.0;
    }
    int count = 0;
    for (const auto& e : eval) count += std::abs(h.dot(e)) < settings.inlier_m;
    if (count > best_count) {
      best_count = count;
      if (is_plane) {
        best.normal = h.head<3>();
        best.offset = h[3];
      } else {
        best.quadric = h.head<6>();
      }
      const double w = std::max(1e-3, static_cast<double>(count) / eval_count);
      const double p_good = std::pow(w, sample_size);
      // Clamp in double: for tiny p_good the count overflows an int.
      const double trials = p_good >= 1.0 ? 1.0 : std::ceil(std::log(1e-3) / std::log1p(-p_good));
      needed = static_cast<int>(std::min<double>(trials, max_iterations));
    }
  }
  if (best_count < 6) return std::nullopt;
  std::vector<const Sample*> inliers;
  for (int pass = 0; pass < 2; ++pass) {
    inliers.clear();
    for (const Sample& s : samples) {
      if (Residual(best, s) < settings.inlier_m) inliers.push_back(&s);
    }
    const bool ok = model == SurfaceModel::kPlane ? FitPlane(inliers, best.normal, best.offset)
                                                  : FitQuadric(inliers, best.quadric);
    if (!ok) return std::nullopt;
  }
  best.inliers = 0;
  for (const Sample& s : samples) best.inliers += Residual(best, s) < settings.inlier_m;
  best.samples = static_cast<int>(n);
  if (model == SurfaceModel::kPlane && best.offset < 0) {  // camera (origin) on the + side
    best.normal = -best.normal;
    best.offset = -best.offset;
  }
  return best;
}

// 255 where min <= height <= max (NaN heights fail both comparisons).
cv::Mat Threshold(const cv::Mat& heights, double min_height, double max_height) {
  cv::Mat above, below;
  cv::compare(heights, cv::Scalar(min_height), above, cv::CMP_GE);
  cv::compare(heights, cv::Scalar(max_height), below, cv::CMP_LE);
  return above & below;
}

// A global surface model is only approximately right under the object (a sagging table, lens
// distortion, Cornell's non-camera depth). Around the chosen blob, re-estimate the table as a
// linear correction h ~ a + b u + c v fitted (trimmed least squares) on the nearby pixels that
// are not the blob, re-threshold there, and keep the component that overlaps the blob most.
void RefineLocally(const cv::Mat& heights, const DepthPlaneSettings& s, cv::Mat& mask) {
  const cv::Rect blob = cv::boundingRect(mask);
  const int margin = std::max(15, std::max(blob.width, blob.height) / 2);
  const cv::Rect roi = cv::Rect(blob.x - margin, blob.y - margin, blob.width + 2 * margin,
                                blob.height + 2 * margin) &
                       cv::Rect(0, 0, mask.cols, mask.rows);
  cv::Mat near_blob;
  cv::dilate(mask(roi), near_blob, cv::getStructuringElement(cv::MORPH_ELLIPSE, {7, 7}));
  // Table candidates: close to the global surface (other objects stand clearly higher). A
  // strided grid of at most ~4000 of them is plenty for three parameters.
  const double table_band = 2.5 * s.min_height_m;
  const int stride = std::max(1, static_cast<int>(std::sqrt(roi.area() / 4000.0)));
  std::vector<Eigen::Vector3d> rows;  // (u, v, h), u and v relative to the roi centre
  rows.reserve(static_cast<size_t>(roi.area() / (stride * stride) + roi.width + roi.height));
  const double cu = roi.width / 2.0, cv_ = roi.height / 2.0;
  for (int v = 0; v < roi.height; v += stride) {
    const float* h = heights.ptr<float>(roi.y + v) + roi.x;
    const uint8_t* excluded = near_blob.ptr<uint8_t>(v);
    for (int u = 0; u < roi.width; u += stride) {
      if (!excluded[u] && std::isfinite(h[u]) && std::abs(h[u]) < table_band) {
        rows.emplace_back(u - cu, v - cv_, h[u]);
      }
    }
  }
  if (rows.size() < 50) return;
  Eigen::Vector3d coeff = Eigen::Vector3d::Zero();  // h ~ coeff . (1, u, v)
  std::vector<const Eigen::Vector3d*> used;
  for (const auto& r : rows) used.push_back(&r);
  for (int pass = 0; pass < 3; ++pass) {
    Eigen::Matrix3d ata = Eigen::Matrix3d::Zero();
    Eigen::Vector3d atb = Eigen::Vector3d::Zero();
    for (const Eigen::Vector3d* r : used) {
      const Eigen::Vector3d f(1.0, r->x(), r->y());
      ata += f * f.transpose();
      atb += f * r->z();
    }
    const Eigen::LDLT<Eigen::Matrix3d> ldlt(ata);
    if (ldlt.info() != Eigen::Success) return;
    coeff = ldlt.solve(atb);
    if (!coeff.allFinite()) return;
    // Trim at 3 robust sigmas (at least the RANSAC inlier distance) and refit.
    std::vector<double> residuals;
    residuals.reserve(rows.size());
    for (const auto& r : rows) {
      residuals.push_back(std::abs(r.z() - coeff.dot(Eigen::Vector3d(1.0, r.x(), r.y()))));
    }
    std::vector<double> sorted = residuals;
    std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
    const double cut = std::max(s.inlier_m, 3.0 * 1.4826 * sorted[sorted.size() / 2]);
    used.clear();
    for (size_t i = 0; i < rows.size(); ++i) {
      if (residuals[i] < cut) used.push_back(&rows[i]);
    }
    if (used.size() < 30) return;
  }
  cv::Mat local(roi.size(), CV_32FC1);
  for (int v = 0; v < roi.height; ++v) {
    const float* h = heights.ptr<float>(roi.y + v) + roi.x;
    float* out = local.ptr<float>(v);
    const double row_offset = coeff[0] + coeff[2] * (v - cv_);
    for (int u = 0; u < roi.width; ++u) {
      out[u] = static_cast<float>(h[u] - (row_offset + coeff[1] * (u - cu)));
    }
  }
  cv::Mat foreground = Threshold(local, s.min_height_m, s.max_height_m);
  if (s.open_radius_px > 0) {
    const int r = s.open_radius_px;
    cv::morphologyEx(foreground, foreground, cv::MORPH_OPEN,
                     cv::getStructuringElement(cv::MORPH_ELLIPSE, {2 * r + 1, 2 * r + 1}));
  }
  cv::Mat labels;
  const int count = cv::connectedComponents(foreground, labels, 8, CV_32S);
  std::vector<int> overlap(static_cast<size_t>(count), 0);
  const cv::Mat blob_roi = mask(roi);
  for (int v = 0; v < roi.height; ++v) {
    const int* l = labels.ptr<int>(v);
    const uint8_t* m = blob_roi.ptr<uint8_t>(v);
    for (int u = 0; u < roi.width; ++u) {
      if (l[u] > 0 && m[u]) ++overlap[static_cast<size_t>(l[u])];
    }
  }
  const auto best = std::max_element(overlap.begin(), overlap.end());
  if (best == overlap.end() || *best == 0) return;
  mask.setTo(0);
  cv::Mat mask_roi = mask(roi);
  cv::compare(labels, cv::Scalar(static_cast<int>(best - overlap.begin())), mask_roi, cv::CMP_EQ);
}

}  // namespace

void DepthPlaneSettings::Validate() const {
  Require(sample_stride_px >= 1 && sample_stride_px <= 64, "sample_stride_px",
          "must be in [1, 64]");
  Require(downsample == 1 || downsample == 2 || downsample == 4, "downsample", "must be 1, 2 or 4");
  Require(ransac_iterations >= 1, "ransac_iterations", "must be >= 1");
  Require(quadric_iterations >= 1, "quadric_iterations", "must be >= 1");
  Require(ransac_eval_points >= 10, "ransac_eval_points", "must be >= 10");
  Require(std::isfinite(inlier_m) && inlier_m > 0, "inlier_m", "must be a positive distance");
  Require(std::isfinite(auto_plane_inlier_fraction) && auto_plane_inlier_fraction >= 0 &&
              auto_plane_inlier_fraction <= 1,
          "auto_plane_inlier_fraction", "must be in [0, 1]");
  Require(std::isfinite(min_height_m) && std::isfinite(max_height_m) && min_height_m >= 0 &&
              min_height_m < max_height_m,
          "min_height_m/max_height_m", "need 0 <= min < max");
  Require(open_radius_px >= 0 && open_radius_px <= 20, "open_radius_px", "must be in [0, 20]");
  Require(close_radius_px >= 0 && close_radius_px <= 20, "close_radius_px", "must be in [0, 20]");
  Require(std::isfinite(min_area_fraction) && std::isfinite(max_area_fraction) &&
              min_area_fraction >= 0 && min_area_fraction < max_area_fraction &&
              max_area_fraction <= 1,
          "min_area_fraction/max_area_fraction", "need 0 <= min < max <= 1");
  Require(std::isfinite(centre_sigma_fraction) && centre_sigma_fraction > 0,
          "centre_sigma_fraction", "must be positive");
  Require(std::isfinite(min_depth_m) && std::isfinite(max_depth_m) && min_depth_m >= 0 &&
              min_depth_m < max_depth_m,
          "min_depth_m/max_depth_m", "need 0 <= min < max");
}

const char* ToString(SurfaceModel model) {
  switch (model) {
    case SurfaceModel::kPlane:
      return "plane";
    case SurfaceModel::kQuadric:
      return "quadric";
    case SurfaceModel::kAuto:
      return "auto";
  }
  return "?";
}

SurfaceModel ParseSurfaceModel(const std::string& name) {
  if (name == "plane") return SurfaceModel::kPlane;
  if (name == "quadric") return SurfaceModel::kQuadric;
  if (name == "auto") return SurfaceModel::kAuto;
  Fail(ErrorKind::kInvalid, "depth_plane.surface",
       "expected \"plane\", \"quadric\" or \"auto\", got \"" + name + "\"");
}

nlohmann::json ToJson(const DepthPlaneSettings& s) {
  return {{"surface", ToString(s.surface)},
          {"downsample", s.downsample},
          {"sample_stride_px", s.sample_stride_px},
          {"ransac_iterations", s.ransac_iterations},
          {"quadric_iterations", s.quadric_iterations},
          {"ransac_eval_points", s.ransac_eval_points},
          {"inlier_m", s.inlier_m},
          {"auto_plane_inlier_fraction", s.auto_plane_inlier_fraction},
          {"min_height_m", s.min_height_m},
          {"max_height_m", s.max_height_m},
          {"open_radius_px", s.open_radius_px},
          {"close_radius_px", s.close_radius_px},
          {"local_refine", s.local_refine},
          {"min_area_fraction", s.min_area_fraction},
          {"max_area_fraction", s.max_area_fraction},
          {"centre_sigma_fraction", s.centre_sigma_fraction},
          {"prefer_off_border", s.prefer_off_border},
          {"min_depth_m", s.min_depth_m},
          {"max_depth_m", s.max_depth_m},
          {"seed", s.seed}};
}

DepthPlaneSettings DepthPlaneSettingsFromJson(const nlohmann::json& json) {
  if (!json.is_object()) Fail(ErrorKind::kParse, "depth_plane", "expected a JSON object");
  DepthPlaneSettings s;
  std::string surface = ToString(s.surface);
  ReadField(json, "surface", surface);
  s.surface = ParseSurfaceModel(surface);
  ReadField(json, "downsample", s.downsample);
  ReadField(json, "sample_stride_px", s.sample_stride_px);
  ReadField(json, "ransac_iterations", s.ransac_iterations);
  ReadField(json, "quadric_iterations", s.quadric_iterations);
  ReadField(json, "ransac_eval_points", s.ransac_eval_points);
  ReadField(json, "inlier_m", s.inlier_m);
  ReadField(json, "auto_plane_inlier_fraction", s.auto_plane_inlier_fraction);
  ReadField(json, "min_height_m", s.min_height_m);
  ReadField(json, "max_height_m", s.max_height_m);
  ReadField(json, "open_radius_px", s.open_radius_px);
  ReadField(json, "close_radius_px", s.close_radius_px);
  ReadField(json, "local_refine", s.local_refine);
  ReadField(json, "min_area_fraction", s.min_area_fraction);
  ReadField(json, "max_area_fraction", s.max_area_fraction);
  ReadField(json, "centre_sigma_fraction", s.centre_sigma_fraction);
  ReadField(json, "prefer_off_border", s.prefer_off_border);
  ReadField(json, "min_depth_m", s.min_depth_m);
  ReadField(json, "max_depth_m", s.max_depth_m);
  ReadField(json, "seed", s.seed);
  s.Validate();
  return s;
}

DepthPlaneSegmenter::DepthPlaneSegmenter(DepthPlaneSettings settings) : settings_(settings) {
  settings_.Validate();
}

cv::Mat DepthPlaneSegmenter::Segment(const Frame& frame) {
  const DepthPlaneSettings& s = settings_;
  const cv::Mat& depth = frame.depth;
  const Intrinsics& k = frame.intrinsics;
  if (depth.empty()) Fail(ErrorKind::kInvalid, "DepthPlaneSegmenter", "frame has no depth image");
  if (depth.type() != CV_32FC1) {
    Fail(ErrorKind::kInvalid, "DepthPlaneSegmenter",
         "depth must be CV_32FC1 metres, got type " + std::to_string(depth.type()));
  }
  if (!k.Valid() || k.width != depth.cols || k.height != depth.rows) {
    Fail(ErrorKind::kInvalid, "DepthPlaneSegmenter",
         "intrinsics (" + std::to_string(k.width) + "x" + std::to_string(k.height) +
             ") must be valid and match the depth image (" + std::to_string(depth.cols) + "x" +
             std::to_string(depth.rows) + ")");
  }
  last_surface_.reset();
  if (s.downsample == 1) return SegmentDepth(depth, k, s.sample_stride_px);
  // Work at 1/downsample resolution (nearest-neighbour: no depth mixing across edges), then
  // bring the mask back to the frame's size.
  const Intrinsics small_k = k.Scaled(1.0 / s.downsample);
  cv::Mat small_depth;
  cv::resize(depth, small_depth, cv::Size(small_k.width, small_k.height), 0, 0, cv::INTER_NEAREST);
  const cv::Mat small_mask =
      SegmentDepth(small_depth, small_k, std::max(1, s.sample_stride_px / s.downsample));
  cv::Mat mask;
  cv::resize(small_mask, mask, depth.size(), 0, 0, cv::INTER_NEAREST);
  return mask;
}

cv::Mat DepthPlaneSegmenter::SegmentDepth(const cv::Mat& depth, const Intrinsics& k,
                                          int sample_stride) {
  const DepthPlaneSettings& s = settings_;
  const int width = depth.cols, height = depth.rows;
  cv::Mat empty = cv::Mat::zeros(depth.size(), CV_8UC1);
  const auto valid = [&](float z) {
    return std::isfinite(z) && z >= s.min_depth_m && z <= s.max_depth_m;
  };

  // Normalised ray coordinates: camera point = z * (rx[u], ry[v], 1).
  std::vector<double> rx(width), ry(height);
  for (int u = 0; u < width; ++u) rx[u] = (u - k.cx) / k.fx;
  for (int v = 0; v < height; ++v) ry[v] = (v - k.cy) / k.fy;

  std::vector<Sample>& samples = samples_;
  samples.clear();
  samples.reserve((width / sample_stride + 1) * (height / sample_stride + 1));
  for (int v = 0; v < height; v += sample_stride) {
    const float* row = depth.ptr<float>(v);
    for (int u = 0; u < width; u += sample_stride) {
      if (valid(row[u])) samples.emplace_back(rx[u], ry[v], row[u]);
    }
  }
  if (samples.size() < 10) return empty;

  std::mt19937_64 rng(s.seed);
  std::optional<SurfaceFit> fit;
  if (s.surface != SurfaceModel::kQuadric) {
    fit = FitSurface(SurfaceModel::kPlane, samples, s, rng);
    if (s.surface == SurfaceModel::kAuto &&
        (!fit || fit->inlier_fraction() < s.auto_plane_inlier_fraction)) {
      fit.reset();
    }
  }
  if (!fit && s.surface != SurfaceModel::kPlane) {
    fit = FitSurface(SurfaceModel::kQuadric, samples, s, rng);
  }
  if (!fit || fit->inlier_fraction() < kMinSurfaceInlierFraction) return empty;
  last_surface_ = fit;

  // Height above the surface for every pixel, towards the camera (NaN without a reading).
  // Buffers are members: re-used across frames of the same size (no page faults per call).
  heights_.create(depth.size(), CV_32FC1);
  foreground_.create(depth.size(), CV_8UC1);
  cv::Mat& heights = heights_;
  cv::Mat& foreground = foreground_;
  const bool plane = fit->model == SurfaceModel::kPlane;
  const Eigen::Vector3d& n = fit->normal;
  const Eigen::Matrix<double, 6, 1>& c = fit->quadric;
  for (int v = 0; v < height; ++v) {
    const float* row = depth.ptr<float>(v);
    float* out = heights.ptr<float>(v);
    uint8_t* fg = foreground.ptr<uint8_t>(v);
    const double y = ry[v];
    // plane: z * (nx x + ny y + nz) + offset; quadric: (a + b x + c3 x^2) - z.
    const double plane_row = n.y() * y + n.z();
    const double quad_a = c[0] + c[2] * y + c[5] * y * y, quad_b = c[1] + c[4] * y;
    for (int u = 0; u < width; ++u) {
      const float z = row[u];
      const double x = rx[u];
      const double h =
          plane ? z * (n.x() * x + plane_row) + fit->offset : quad_a + x * (quad_b + c[3] * x) - z;
      const bool ok = valid(z);
      out[u] = ok ? static_cast<float>(h) : std::numeric_limits<float>::quiet_NaN();
      fg[u] = (ok && h >= s.min_height_m && h <= s.max_height_m) ? 255 : 0;
    }
  }
  if (s.open_radius_px > 0) {
    const int r = s.open_radius_px;
    cv::morphologyEx(foreground, foreground, cv::MORPH_OPEN,
                     cv::getStructuringElement(cv::MORPH_ELLIPSE, {2 * r + 1, 2 * r + 1}));
  }

  cv::Mat& labels = labels_;
  cv::Mat stats, centroids;
  const int count =
      cv::connectedComponentsWithStats(foreground, labels, stats, centroids, 8, CV_32S);
  const double image_area = static_cast<double>(width) * height;
  const double sigma = s.centre_sigma_fraction * std::min(width, height);
  int best = -1, best_border = -1;
  double best_score = -1.0, best_border_score = -1.0;
  for (int i = 1; i < count; ++i) {
    const int area = stats.at<int>(i, cv::CC_STAT_AREA);
    if (area < s.min_area_fraction * image_area || area > s.max_area_fraction * image_area)
      continue;
    const int left = stats.at<int>(i, cv::CC_STAT_LEFT), top = stats.at<int>(i, cv::CC_STAT_TOP);
    const int w = stats.at<int>(i, cv::CC_STAT_WIDTH), h = stats.at<int>(i, cv::CC_STAT_HEIGHT);
    const bool border = left == 0 || top == 0 || left + w == width || top + h == height;
    const double dx = centroids.at<double>(i, 0) - k.cx, dy = centroids.at<double>(i, 1) - k.cy;
    const double score = area * std::exp(-0.5 * (dx * dx + dy * dy) / (sigma * sigma));
    if (border && s.prefer_off_border) {
      if (score > best_border_score) best_border_score = score, best_border = i;
    } else if (score > best_score) {
      best_score = score, best = i;
    }
  }
  if (best < 0) best = best_border;
  if (best < 0) return empty;

  cv::Mat mask;
  cv::compare(labels, cv::Scalar(best), mask, cv::CMP_EQ);
  if (s.local_refine) RefineLocally(heights, s, mask);
  // Close and fill holes inside the blob's box only (dark or specular patches on the object).
  const int r = s.close_radius_px;
  const cv::Rect blob = cv::boundingRect(mask);
  const cv::Rect box =
      cv::Rect(blob.x - r - 1, blob.y - r - 1, blob.width + 2 * r + 2, blob.height + 2 * r + 2) &
      cv::Rect(0, 0, width, height);
  cv::Mat mask_box = mask(box);
  if (r > 0) {
    cv::morphologyEx(mask_box, mask_box, cv::MORPH_CLOSE,
                     cv::getStructuringElement(cv::MORPH_ELLIPSE, {2 * r + 1, 2 * r + 1}), {-1, -1},
                     1, cv::BORDER_CONSTANT, cv::Scalar(0));
  }
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(mask_box, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
  cv::drawContours(mask_box, contours, -1, cv::Scalar(255), cv::FILLED);
  return mask;
}

}  // namespace eta
