#include "sim/real_robot/ros_camera.hpp"

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <limits>

#include "engine/core/error.hpp"

namespace eta::ros1 {
namespace {

constexpr size_t kKeptFrames = 8;  // per stream: ~0.25 s at 30 Hz is plenty for pairing

void CheckLayout(const sensor_msgs::Image& image, int bytes_per_pixel, const std::string& topic) {
  if (image.width == 0 || image.height == 0)
    Fail(ErrorKind::kInvalid, topic, "image has zero size");
  if (image.is_bigendian)
    Fail(ErrorKind::kUnsupported, topic, "big-endian images are not supported");
  if (image.step < image.width * static_cast<uint32_t>(bytes_per_pixel) ||
      image.data.size() < static_cast<size_t>(image.step) * image.height) {
    Fail(ErrorKind::kInvalid, topic,
         "image data shorter than step x height (step " + std::to_string(image.step) + ", " +
             std::to_string(image.data.size()) + " bytes)");
  }
}

cv::Mat Wrap(const sensor_msgs::Image& image, int type) {
  // The message owns the bytes; cv::Mat only views them (callers clone or convert).
  return cv::Mat(static_cast<int>(image.height), static_cast<int>(image.width), type,
                 const_cast<uint8_t*>(image.data.data()), image.step);
}

}  // namespace

cv::Mat ImageToRgb(const sensor_msgs::Image& image, const std::string& topic) {
  CheckLayout(image, 3, topic);
  if (image.encoding == "rgb8") return Wrap(image, CV_8UC3).clone();
  if (image.encoding == "bgr8") {
    cv::Mat rgb;
    cv::cvtColor(Wrap(image, CV_8UC3), rgb, cv::COLOR_BGR2RGB);
    return rgb;
  }
  Fail(ErrorKind::kUnsupported, topic,
       "colour encoding '" + image.encoding + "'; expected rgb8 or bgr8");
}

cv::Mat ImageToDepthMetres(const sensor_msgs::Image& image, const std::string& topic) {
  if (image.encoding == "16UC1" || image.encoding == "mono16") {
    CheckLayout(image, 2, topic);
    cv::Mat metres;
    Wrap(image, CV_16UC1).convertTo(metres, CV_32FC1, 0.001);  // millimetres; 0 stays "no reading"
    return metres;
  }
  if (image.encoding == "32FC1") {
    CheckLayout(image, 4, topic);
    return Wrap(image, CV_32FC1).clone();
  }
  Fail(ErrorKind::kUnsupported, topic,
       "depth encoding '" + image.encoding + "'; expected 16UC1 (mm) or 32FC1 (m)");
}

Intrinsics IntrinsicsFromCameraInfo(const sensor_msgs::CameraInfo& info, const std::string& topic) {
  Intrinsics k;
  k.width = static_cast<int>(info.width);
  k.height = static_cast<int>(info.height);
  k.fx = info.K[0];
  k.cx = info.K[2];
  k.fy = info.K[4];
  k.cy = info.K[5];
  if (!k.Valid())
    Fail(ErrorKind::kInvalid, topic, "camera info K / size not a valid pinhole camera");
  return k;
}

RosCamera::RosCamera(ros::NodeHandle& node, const RosRobotConfig& config,
                     const Interlock& interlock, std::function<CameraPose()> pose_now)
    : config_(config), interlock_(interlock), pose_now_(std::move(pose_now)) {
  rgb_sub_ = node.subscribe(config.topics.rgb, 2, &RosCamera::OnRgb, this);
  depth_sub_ = node.subscribe(config.topics.depth, 2, &RosCamera::OnDepth, this);
  info_sub_ = node.subscribe(config.topics.camera_info, 2, &RosCamera::OnInfo, this);
}

void RosCamera::OnRgb(const sensor_msgs::ImageConstPtr& image) {
  std::lock_guard lock(mutex_);
  rgb_.push_back(image);
  if (rgb_.size() > kKeptFrames) rgb_.pop_front();
  last_rgb_ = std::chrono::steady_clock::now();
  arrived_.notify_all();
}

void RosCamera::OnDepth(const sensor_msgs::ImageConstPtr& image) {
  std::lock_guard lock(mutex_);
  depth_.push_back(image);
  if (depth_.size() > kKeptFrames) depth_.pop_front();
  last_depth_ = std::chrono::steady_clock::now();
  arrived_.notify_all();
}

void RosCamera::OnInfo(const sensor_msgs::CameraInfoConstPtr& info) {
  std::optional<Intrinsics> k;
  try {
    k = IntrinsicsFromCameraInfo(*info, config_.topics.camera_info);
  } catch (const Error& e) {
    ROS_WARN_THROTTLE(5.0, "%s", e.what());
    return;
  }
  std::lock_guard lock(mutex_);
  intrinsics_ = k;
  arrived_.notify_all();
}

std::optional<std::pair<sensor_msgs::ImageConstPtr, sensor_msgs::ImageConstPtr>>
RosCamera::FindPair() const {
  for (auto r = rgb_.rbegin(); r != rgb_.rend(); ++r) {
    if ((*r)->header.stamp < not_before_) break;
    for (auto d = depth_.rbegin(); d != depth_.rend(); ++d) {
      if ((*d)->header.stamp < not_before_) break;
      if (std::abs(((*r)->header.stamp - (*d)->header.stamp).toSec()) <=
          config_.frame_sync_tolerance_s) {
        return std::make_pair(*r, *d);
      }
    }
  }
  return std::nullopt;
}

Intrinsics RosCamera::intrinsics() const {
  std::lock_guard lock(mutex_);
  if (!intrinsics_) {
    Fail(ErrorKind::kResource, config_.topics.camera_info, "no camera info received yet");
  }
  return *intrinsics_;
}

void RosCamera::set_not_before(const ros::Time& stamp) {
  std::lock_guard lock(mutex_);
  not_before_ = stamp;
}

bool RosCamera::WaitReady(double timeout_s) {
  std::unique_lock lock(mutex_);
  return arrived_.wait_for(lock, std::chrono::duration<double>(timeout_s),
                           [&] { return intrinsics_.has_value() && FindPair().has_value(); });
}

std::optional<RosCamera::SteadyTime> RosCamera::last_message() const {
  std::lock_guard lock(mutex_);
  if (!last_rgb_ || !last_depth_) return std::nullopt;
  return std::min(*last_rgb_, *last_depth_);  // the staler of the two streams
}

std::string RosCamera::topics() const { return config_.topics.rgb + " + " + config_.topics.depth; }

Frame RosCamera::Capture() {
  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::duration<double>(config_.camera_timeout_s);
  std::unique_lock lock(mutex_);
  std::optional<std::pair<sensor_msgs::ImageConstPtr, sensor_msgs::ImageConstPtr>> pair;
  while (!(pair = FindPair()) || !intrinsics_) {
    lock.unlock();
    interlock_.ThrowIfPaused();
    lock.lock();
    if (std::chrono::steady_clock::now() > deadline) {
      Fail(ErrorKind::kResource, topics(),
           "no colour/depth pair within " + std::to_string(config_.frame_sync_tolerance_s) +
               " s of each other and newer than the last motion arrived within " +
               std::to_string(config_.camera_timeout_s) + " s");
    }
    arrived_.wait_for(lock, std::chrono::milliseconds(10));
  }
  const Intrinsics k = *intrinsics_;
  const int64_t sequence = sequence_++;
  lock.unlock();
  Frame frame;
  frame.rgb = ImageToRgb(*pair->first, config_.topics.rgb);
  frame.depth = ImageToDepthMetres(*pair->second, config_.topics.depth);
  if (frame.rgb.size() != frame.depth.size()) {
    Fail(ErrorKind::kInvalid, topics(),
         "colour and depth sizes differ: is the depth aligned to colour?");
  }
  if (frame.rgb.cols != k.width || frame.rgb.rows != k.height) {
    Fail(ErrorKind::kInvalid, config_.topics.camera_info,
         "camera info size differs from the images");
  }
  frame.intrinsics = k;
  frame.pose = pose_now_();
  frame.stamp_s = pair->first->header.stamp.toSec();
  frame.sequence = sequence;
  return frame;
}

}  // namespace eta::ros1
