// Timing of the per-view perception and assessment work at 640x480 (the exploration step budget
// is <= 20 ms for render + detect + segment + hull + score). Prints figures; asserts nothing.
//   eta_assess_bench [repetitions]   (uses ETA_SHARED_DIR for the Cornell images when set)
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <functional>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include <string>
#include <vector>

#include "engine/assess/assessor.hpp"
#include "engine/perception/depth_plane_segmenter.hpp"
#include "engine/perception/instance_segmenter.hpp"

namespace {

using Clock = std::chrono::steady_clock;

struct Stats {
  double mean_ms = 0, min_ms = 0, p90_ms = 0;
  double cpu_ms = 0;  // process CPU time per call (all threads): less sensitive to other load
};

double ProcessCpuMs() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return t.tv_sec * 1e3 + t.tv_nsec * 1e-6;
}

Stats Time(int repetitions, const std::function<void()>& work) {
  std::vector<double> ms;
  const double cpu0 = ProcessCpuMs();
  for (int i = 0; i < repetitions; ++i) {
    const auto t0 = Clock::now();
    work();
    ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
  }
  std::sort(ms.begin(), ms.end());
  Stats s;
  s.cpu_ms = (ProcessCpuMs() - cpu0) / repetitions;
  for (double v : ms) s.mean_ms += v / ms.size();
  s.min_ms = ms.front();
  s.p90_ms = ms[static_cast<size_t>(0.9 * (ms.size() - 1))];
  return s;
}

void Print(const char* what, const Stats& s) {
  std::printf("  %-44s wall mean %6.3f  min %6.3f  p90 %6.3f   cpu %6.3f ms\n", what, s.mean_ms,
              s.min_ms, s.p90_ms, s.cpu_ms);
}

// An oblique tabletop: plane z = 0 seen from 0.4 m at 60 degrees elevation, a 10x6x4 cm box.
eta::Frame SyntheticFrame() {
  eta::Frame f;
  const eta::Intrinsics k = eta::Intrinsics::D435();
  f.intrinsics = k;
  const Eigen::Vector3d target(0.5, 0.0, 0.02);
  const Eigen::Vector3d eye = target + 0.4 * Eigen::Vector3d(-0.5, 0.0, 0.866);
  f.pose = eta::CameraPose::LookAt(eye, target);
  f.depth.create(k.height, k.width, CV_32FC1);
  f.instance_ids = cv::Mat::zeros(k.height, k.width, CV_32SC1);
  std::mt19937_64 rng(1);
  std::normal_distribution<double> noise(0.0, 0.001);
  const Eigen::Vector3d lo(0.45, -0.03, 0.0), hi(0.55, 0.03, 0.04);
  for (int v = 0; v < k.height; ++v) {
    for (int u = 0; u < k.width; ++u) {
      const Eigen::Vector3d d = f.pose.camera_to_world.linear() *
                                Eigen::Vector3d((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1);
      double t = -eye.z() / d.z();
      double t0 = 0, t1 = 1e9;
      for (int i = 0; i < 3; ++i) {
        double a = (lo[i] - eye[i]) / d[i], b = (hi[i] - eye[i]) / d[i];
        if (a > b) std::swap(a, b);
        t0 = std::max(t0, a);
        t1 = std::min(t1, b);
      }
      const bool box = t0 <= t1 && t0 < t;
      if (box) t = t0;
      f.depth.at<float>(v, u) = static_cast<float>(t + noise(rng));
      f.instance_ids.at<int32_t>(v, u) = box ? 5 : 1;
    }
  }
  return f;
}

std::vector<eta::ImageGrasp> Candidates(const Eigen::Vector2d& around, int count) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> offset(-25, 25), width(10, 40), angle(-1.5, 1.5);
  std::vector<eta::ImageGrasp> out;
  for (int i = 0; i < count; ++i) {
    out.push_back(
        {around.x() + offset(rng), around.y() + offset(rng), width(rng), angle(rng), 0.8, 0.0});
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  const int repetitions = argc > 1 ? std::max(1, std::atoi(argv[1])) : 100;
  const eta::Frame frame = SyntheticFrame();
  eta::InstanceMaskSegmenter instance(5);
  eta::DepthPlaneSegmenter depth_plane;
  const cv::Mat mask = instance.Segment(frame);
  const eta::ObjectHull hull = eta::ComputeObjectHull(mask);
  const auto candidates = Candidates(hull.centroid, 10);
  eta::ArmKinematics arm;
  const auto reach = std::make_shared<eta::IkReachability>(arm);
  const eta::GraspAssessor assessor({}, reach);

  std::printf("640x480, %d repetitions (2-core machine shared with other builds: see min)\n",
              repetitions);
  std::printf("synthetic oblique tabletop:\n");
  Print("segment: instance ids", Time(repetitions, [&] { instance.Segment(frame); }));
  Print("segment: depth plane (RANSAC + CC + refine)",
        Time(repetitions, [&] { depth_plane.Segment(frame); }));
  eta::DepthPlaneSettings half;
  half.downsample = 2;
  eta::DepthPlaneSegmenter depth_plane_half(half);
  Print("segment: depth plane at 1/2 resolution",
        Time(repetitions, [&] { depth_plane_half.Segment(frame); }));
  Print("hull + centroid", Time(repetitions, [&] { eta::ComputeObjectHull(mask); }));
  Print("assess 10 candidates (incl. hull, IK)",
        Time(repetitions, [&] { assessor.Assess(frame, candidates, mask); }));
  Print("instance mask + assess 10 candidates",
        Time(repetitions, [&] { assessor.Assess(frame, candidates, instance.Segment(frame)); }));
  Print("depth-plane mask + assess 10 candidates",
        Time(repetitions, [&] { assessor.Assess(frame, candidates, depth_plane.Segment(frame)); }));
  const Eigen::Isometry3d tcp =
      arm.Forward((eta::JointVector() << 0.3, -1.2, 1.4, -1.7, -1.5, 0.4).finished());
  Print("IK: all analytic solutions for one pose", Time(repetitions * 10, [&] { arm.Solve(tcp); }));
  const eta::ViewDecision d = assessor.Assess(frame, candidates, mask);
  int kept = 0;
  for (const auto& r : d.candidates) kept += r.kept ? 1 : 0;
  std::printf("  (decision: %s, %d of %zu kept, %s)\n", eta::ToString(d.action), kept,
              d.candidates.size(), d.reason.c_str());

  if (const char* shared = std::getenv("ETA_SHARED_DIR")) {
    const auto path = std::filesystem::path(shared) / "reference/cornell/pcd0100d.tiff";
    if (std::filesystem::exists(path)) {
      eta::Frame cornell;
      cornell.depth = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
      std::printf("Cornell pcd0100 (quadric surface):\n");
      Print("segment: depth plane (auto -> quadric)",
            Time(repetitions, [&] { depth_plane.Segment(cornell); }));
      Print("segment: depth plane at 1/2 resolution",
            Time(repetitions, [&] { depth_plane_half.Segment(cornell); }));
    }
  }
  return 0;
}
