// `eta bench gnet`: medians of the GNet forward pass, the whole predict call and one training step.
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <functional>
#include <nlohmann/json.hpp>

#include "app/commands.hpp"
#include "engine/core/error.hpp"
#include "engine/dataset/images.hpp"
#include "engine/gnet/detector.hpp"
#include "engine/gnet/trainer.hpp"

namespace eta::app {
namespace {

double ProcessCpuMs() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return 1e3 * static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_nsec);
}

// Medians of wall time and of the CPU time the process used (all threads): on a shared machine
// the wall time also counts the time other programs held the cores.
struct Timing {
  double wall_ms = 0.0, cpu_ms = 0.0;
};

Timing Median(int iterations, int warmup, const std::function<void()>& run) {
  for (int i = 0; i < warmup; ++i) run();
  std::vector<double> wall, cpu;
  for (int i = 0; i < iterations; ++i) {
    const double cpu_start = ProcessCpuMs();
    const auto start = std::chrono::steady_clock::now();
    run();
    wall.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
            .count());
    cpu.push_back(ProcessCpuMs() - cpu_start);
  }
  std::sort(wall.begin(), wall.end());
  std::sort(cpu.begin(), cpu.end());
  return {wall[wall.size() / 2], cpu[cpu.size() / 2]};
}

// A table at 0.75 m with a box on it, 640x480, and a few missing readings (as a real sensor has).
cv::Mat SyntheticFrame() {
  cv::Mat depth(480, 640, CV_32FC1, cv::Scalar(0.75));
  const GraspRectangle body = ToRectangle({330, 235, 40, 0.4, 1, 90});
  std::vector<cv::Point> polygon;
  for (const auto& c : body.corners) polygon.emplace_back(cvRound(c.x()), cvRound(c.y()));
  cv::fillConvexPoly(depth, polygon, cv::Scalar(0.69));
  cv::RNG rng(1);
  for (int i = 0; i < 40; ++i) depth.at<float>(rng.uniform(100, 380), rng.uniform(180, 460)) = 0.0f;
  return depth;
}

}  // namespace

int RunBenchGnet(Args& args) {
  const int iterations = args.Int("--iterations", 30);
  const int train_iterations = args.Int("--train-iterations", 7);
  const GnetArchitecture architecture = ParseGnetArchitecture(args.ValueOr("--arch", "ggcnn"));
  const std::optional<std::string> weights = args.Value("--weights");
  const std::optional<std::string> depth_path = args.Value("--depth");
  const int threads = args.Int("--threads", 0);
  const bool json = args.Flag("--json");
  args.Finish();
  ConfigureTorchRuntime();
  if (threads > 0) SetTorchThreads(threads);
  if (iterations < 1 || train_iterations < 1)
    Fail(ErrorKind::kInvalid, "--iterations", "must be >= 1");

  GraspDetector detector(weights ? GraspNetwork::Load(*weights)
                                 : GraspNetwork::Create(architecture, 1, 0));
  if (detector.network().info().input_channels != 1) {
    Fail(ErrorKind::kInvalid, "--weights", "the benchmark runs depth-only networks");
  }
  const cv::Mat frame = depth_path ? ReadDepthImage(*depth_path) : SyntheticFrame();
  const std::vector<cv::Mat> input =
      PrepareGnetInput(frame, CentredCropOrigin(frame.size()), cv::Mat(), 1);

  GraspNetwork& network = detector.network();
  const Timing forward = Median(iterations, 3, [&] { network.Forward(input); });
  const Timing reference =
      Median(std::max(3, iterations / 10), 1, [&] { network.ForwardReference(input); });
  const Timing predict =
      Median(iterations, 3, [&] { detector.Predict(frame, std::nullopt, cv::Mat(), 5); });

  // One training step: batch 8, Adam, Smooth L1, on a copy so the benchmarked weights stay put.
  GraspNetwork trained = network.Clone();
  std::vector<TrainingSample> samples;
  for (int i = 0; i < 8; ++i) {
    const GraspRectangle grasp = ToRectangle({150.0 + 5 * i, 150.0 - 3 * i, 60, 0.2 * i, 1, 30});
    samples.push_back({input, DrawTargetMaps({grasp}, cv::Size(300, 300))});
  }
  std::vector<const TrainingSample*> batch;
  for (const auto& s : samples) batch.push_back(&s);
  GnetTrainer trainer(trained, TrainerSettings{});
  const Timing train_step = Median(train_iterations, 2, [&] { trainer.Step(batch); });

  if (json) {
    const nlohmann::json out = {
        {"architecture", ToString(network.info().architecture)},
        {"weights", weights.value_or("random init")},
        {"iterations", iterations},
        {"threads", TorchThreads()},
        {"forward_ms", forward.wall_ms},
        {"forward_reference_ms", reference.wall_ms},
        {"predict_ms", predict.wall_ms},
        {"train_step_ms", train_step.wall_ms},
        {"forward_cpu_ms", forward.cpu_ms},
        {"forward_reference_cpu_ms", reference.cpu_ms},
        {"predict_cpu_ms", predict.cpu_ms},
        {"train_step_cpu_ms", train_step.cpu_ms},
        {"train_batch", 8},
    };
    std::printf("%s\n", out.dump(2).c_str());
    return 0;
  }
  std::printf("%s (%s), %d thread(s), medians of %d runs\n", ToString(network.info().architecture),
              weights.value_or("random init").c_str(), TorchThreads(), iterations);
  std::printf("                          wall ms   cpu ms (all threads)\n");
  std::printf("  forward 1x1x300x300     %8.2f %8.2f  (stock layers: %.2f / %.2f)\n",
              forward.wall_ms, forward.cpu_ms, reference.wall_ms, reference.cpu_ms);
  std::printf("  predict (640x480 frame) %8.2f %8.2f\n", predict.wall_ms, predict.cpu_ms);
  std::printf("  train step (batch 8)    %8.2f %8.2f\n", train_step.wall_ms, train_step.cpu_ms);
  return 0;
}

}  // namespace eta::app
