// The ROS 1 backend against a real master on loopback and the test robot node (robot_node.cpp),
// which serves the backend's goals from the Bullet simulation and publishes its rendered camera.
#include "sim/real_robot/ros_robot.hpp"

#include <gtest/gtest.h>
#include <signal.h>

#include <atomic>
#include <chrono>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <thread>

#include "engine/assess/reachability.hpp"
#include "engine/core/error.hpp"
#include "engine/gnet/detector.hpp"
#include "engine/gnet/network.hpp"
#include "engine/loop/episode.hpp"
#include "engine/loop/step_recorder.hpp"
#include "engine/perception/depth_plane_segmenter.hpp"
#include "engine/session/session.hpp"
#include "sim/real_robot/ros_node.hpp"
#include "sim/robot/sim_robot.hpp"
#include "tests/sim/real_robot/node_io.hpp"
#include "tests/sim/real_robot/ros_fixture.hpp"
#include "tests/support/golden.hpp"

namespace eta::ros1 {
namespace {

using Clock = std::chrono::steady_clock;
using testing::ChildProcess;
using testing::RosMasterFixture;

double Seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

// One master per test process, started before the first test and stopped by PID after the last.
class RosEnvironment : public ::testing::Environment {
 public:
  void SetUp() override {
    master_ = std::make_unique<RosMasterFixture>();
    StartRos("eta_ros_test", 20.0);
  }
  void TearDown() override { master_.reset(); }
  static const RosMasterFixture& master() { return *master_; }

 private:
  static inline std::unique_ptr<RosMasterFixture> master_;
};

const ::testing::Environment* const kEnvironment =
    ::testing::AddGlobalTestEnvironment(new RosEnvironment);

struct Cell {
  RosRobotConfig config;
  std::filesystem::path dir;
  std::unique_ptr<ChildProcess> node;

  explicit Cell(RosRobotConfig c, std::vector<std::string> node_flags = {}) : config(std::move(c)) {
    dir = RosEnvironment::master().home() /
          ::testing::UnitTest::GetInstance()->current_test_info()->name();
    std::filesystem::create_directories(dir);
    const auto path = dir / "robot.json";
    std::ofstream(path) << ToJson(config).dump(2);
    std::vector<std::string> argv = {ETA_TEST_ROBOT_NODE, "--config", path.string()};
    argv.insert(argv.end(), node_flags.begin(), node_flags.end());
    node = std::make_unique<ChildProcess>(argv, dir / "node.log");
  }
  std::string NodeLog() const {
    std::ifstream in(dir / "node.log");
    return std::string(std::istreambuf_iterator<char>(in), {});
  }
};

RosRobotConfig FastConfig() {
  RosRobotConfig config;
  config.dry_run = false;
  config.speed_scaling = 1.0;
  config.connect_timeout_s = 60.0;  // the node loads meshes and a GL context first
  // Tests that are not about the watchdog tolerate a render stalled by a busy machine; the kill
  // test sets the default 0.5 s back.
  config.watchdog_s = 3.0;
  return config;
}

GraspDetector MakeDetector() {
  const std::string shared = eta::testing::SharedDir();
  const std::string weights =
      shared + "/reference/ggcnn-cornell/ggcnn_epoch_23_cornell_statedict.pt";
  if (!shared.empty() && std::filesystem::exists(weights)) return GraspDetector::Load(weights);
  return GraspDetector(GraspNetwork::Create(GnetArchitecture::kGgcnn, 1, 7));
}

LoopSettings GraspingSettings() {
  LoopSettings settings;  // as the loop test: any kept candidate triggers the grasp
  settings.assess.quality.epsilon = 0.0;
  settings.assess.embodied.width_min_fraction = 0.0;
  settings.assess.embodied.width_max_fraction = 1.0;
  settings.assess.quality.min_width_px = 0.5;
  return settings;
}

// The real-robot path runs the same engine episode as the simulator (no knowledge, no adaptation).
EpisodeObject CellObject(const std::string& name, const std::string& category,
                         const RosRobotConfig& config) {
  EpisodeObject object;
  object.name = name;
  object.category = category;
  object.target = config.target;
  return object;
}

TEST(RosRobot, FullEpisodeOverRos) {
  Cell cell(FastConfig(), {"--object", "cube_block"});
  RosRobot robot(cell.config);
  GraspDetector detector = MakeDetector();
  DepthPlaneSegmenter segmenter;
  EpisodeSettings settings{GraspingSettings(), AdaptSettings{}};
  settings.adapt.enabled = false;
  Episode episode(robot, detector, segmenter,
                  std::make_shared<IkReachability>(robot.gate().arm(), robot.grasp_motion()),
                  /*knowledge=*/nullptr, settings);
  episode.Begin(CellObject("cube_block", "block", cell.config));
  const ExplorationLoop& loop = episode.loop();
  SessionInfo info;
  info.name = "ros episode";
  SessionWriter session = SessionWriter::Create(cell.dir / "session", info);
  StepRecorder recorder(session);
  int views = 0, masked = 0, grasps = 0, appended = 0;
  while (!episode.done()) {
    const StepRecord& step = episode.Step();
    if (recorder.Record(step, "cube_block", 0) >= 0) {
      ++appended;
    }
    if (step.kind == StepKind::kGrasp) {
      ++grasps;
      ASSERT_TRUE(step.outcome);
      EXPECT_TRUE(step.outcome->attempted) << step.outcome->message;
      continue;
    }
    if (!step.reachable) continue;
    ++views;
    ASSERT_EQ(step.frame.rgb.type(), CV_8UC3);
    ASSERT_EQ(step.frame.depth.type(), CV_32FC1);
    ASSERT_EQ(step.frame.rgb.size(), cv::Size(640, 480));
    // The frame carries the pose the arm reported, within the completion tolerance of the goal.
    const CameraPose& wanted = loop.viewpoints()[static_cast<size_t>(step.viewpoint)].pose;
    EXPECT_LT((step.frame.pose.position() - wanted.position()).norm(), 0.003);
    const float centre = step.frame.depth.at<float>(240, 320);
    EXPECT_GT(centre, 0.2f);
    EXPECT_LT(centre, 0.8f);
    masked += cv::countNonZero(step.mask) > 0 ? 1 : 0;
  }
  const EpisodeSummary& summary = loop.summary();
  EXPECT_GE(views, 1);
  EXPECT_GE(masked, 1) << "depth segmentation found the object in no view";
  EXPECT_EQ(grasps, summary.decided_grasp ? 1 : 0);
  // One goal per view, three per executed grasp (pre-grasp, grasp, lift).
  EXPECT_EQ(robot.status().goals_published, views + 3 * grasps);
  const SessionReader reader = SessionReader::Open(cell.dir / "session");
  EXPECT_EQ(static_cast<int>(reader.steps().size()), appended);
  std::printf("episode over ROS: %d views, decided %s, grasp %s (%s)\n", views,
              summary.decided_grasp ? "yes" : "no", summary.grasp_success ? "held" : "not held",
              summary.outcome_message.c_str());
  if (summary.grasp_attempted) {
    const std::string log = cell.NodeLog();
    const auto at = log.find("robot node: grasp");
    ASSERT_NE(at, std::string::npos) << "the node ran no grasp";
    std::printf("%s", log.substr(at, log.find('\n', at) - at + 1).c_str());
  }
}

size_t Count(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

// The switch end to end: `eta explore --robot ros` with the dry run confirmed by --confirm-all,
// and SIGINT turned into STOP (the episode ends with the remaining views refused, exit 0).
TEST(RosRobot, EtaExploreRobotRosRunsHeadlessAndSigintIsStop) {
  RosRobotConfig config = FastConfig();
  config.dry_run = true;
  Cell cell(config, {"--object", "comb"});
  std::filesystem::path weights =
      eta::testing::SharedDir() + "/reference/ggcnn-cornell/ggcnn_epoch_23_cornell_statedict.pt";
  if (eta::testing::SharedDir().empty() || !std::filesystem::exists(weights)) {
    weights = cell.dir / "random_ggcnn.pt";
    GraspNetwork::Create(GnetArchitecture::kGgcnn, 1, 7).Save(weights);
  }
  const auto log_path = cell.dir / "eta.log";
  ChildProcess eta(
      {ETA_BINARY, "explore", "--robot", "ros", "--config", (cell.dir / "robot.json").string(),
       "--confirm-all", "--object", "comb", "--epsilon", "1e9", "--weights", weights.string(),
       "--session", (cell.dir / "session").string()},
      log_path);
  const auto read_log = [&] {
    std::ifstream in(log_path);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  const auto deadline = Clock::now() + std::chrono::seconds(120);
  while (Count(read_log(), "confirmed (--confirm-all)") < 3 && Clock::now() < deadline) {
    ASSERT_TRUE(eta.running()) << read_log();
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ASSERT_GE(Count(read_log(), "confirmed (--confirm-all)"), 3u) << read_log();
  eta.Signal(SIGINT);
  const int status = eta.Wait(60);
  const std::string log = read_log();
  EXPECT_EQ(status, 0) << log;
  EXPECT_NE(log.find("dry run ON"), std::string::npos) << log;
  EXPECT_NE(log.find("skipped: stopped by user (STOP)"), std::string::npos) << log;
  const size_t confirmed = Count(log, "confirmed (--confirm-all)");
  EXPECT_LT(confirmed, 12u);  // nothing was sent after the STOP
  const SessionReader reader = SessionReader::Open(cell.dir / "session");
  // One recorded view per confirmed motion, but for the one the STOP may have cancelled.
  EXPECT_LE(reader.steps().size(), confirmed);
  EXPECT_GE(reader.steps().size() + 1, confirmed);
}

TEST(RosRobot, NodeKilledMidEpisodeStopsTheLoopAndKeepsTheSession) {
  RosRobotConfig config = FastConfig();
  config.watchdog_s = RosRobotConfig().watchdog_s;  // the 0.5 s
  ASSERT_EQ(config.watchdog_s, 0.5);
  Cell cell(config, {"--object", "comb"});
  RosRobot robot(cell.config);
  GraspDetector detector = MakeDetector();
  DepthPlaneSegmenter segmenter;
  LoopSettings settings;
  settings.assess.quality.epsilon = 1e9;  // never grasps: all twelve views, time to kill mid-way
  Episode episode(robot, detector, segmenter,
                  std::make_shared<IkReachability>(robot.gate().arm(), robot.grasp_motion()),
                  /*knowledge=*/nullptr, EpisodeSettings{settings, AdaptSettings{}});
  episode.Begin(CellObject("comb", "handle", cell.config));
  const ExplorationLoop& loop = episode.loop();
  SessionInfo info;
  info.name = "killed";
  SessionWriter session = SessionWriter::Create(cell.dir / "session", info);
  StepRecorder recorder(session);
  int appended = 0;
  std::atomic<bool> killed{false};
  Clock::time_point kill_time;
  std::thread killer;
  std::optional<Clock::time_point> stop_time;
  std::string stop_message;
  int64_t goals_at_stop = 0;
  while (!episode.done()) {
    try {
      const StepRecord& step = episode.Step();
      if (recorder.Record(step, "comb", 0) >= 0) ++appended;
      if (appended == 2 && !killer.joinable()) {
        killer = std::thread([&] {
          std::this_thread::sleep_for(std::chrono::milliseconds(30));  // inside the next step
          kill_time = Clock::now();
          cell.node->Kill(SIGKILL);
          killed = true;
        });
      }
    } catch (const Error& e) {
      stop_time = Clock::now();
      stop_message = e.what();
      goals_at_stop = robot.status().goals_published;
      break;
    }
  }
  if (killer.joinable()) killer.join();
  ASSERT_TRUE(killed);
  ASSERT_TRUE(stop_time) << "the loop ran to the end without noticing the dead robot";
  const double latency = Seconds(kill_time, *stop_time);
  std::printf("kill -> loop stopped: %.3f s (%s)\n", latency, stop_message.c_str());
  EXPECT_NE(stop_message.find("watchdog"), std::string::npos) << stop_message;
  EXPECT_NE(stop_message.find("silent"), std::string::npos) << stop_message;
  // Silence must exceed 0.5 s before the watchdog may call it a failure; it then acts within
  // one 10 ms poll. Bound: the 0.5 s limit plus 0.1 s.
  EXPECT_LE(latency, cell.config.watchdog_s + 0.1);
  EXPECT_EQ(robot.status().state, InterlockState::kPaused);
  // Paused: every further call throws and nothing more is published.
  EXPECT_THROW(robot.MoveCameraTo(loop.viewpoints()[0].pose), Error);
  EXPECT_EQ(robot.status().goals_published, goals_at_stop);
  // The session holds exactly the steps completed before the kill, each loadable.
  const SessionReader reader = SessionReader::Open(cell.dir / "session");
  ASSERT_EQ(static_cast<int>(reader.steps().size()), appended);
  ASSERT_GE(appended, 2);
  for (const auto& entry : reader.steps()) EXPECT_NO_THROW(reader.LoadStep(entry.index));
}

TEST(RosRobot, PoseOutsideTheWorkspaceIsNeverPublished) {
  RosRobotConfig config = FastConfig();
  Cell cell(config, {"--object", "comb", "--speed-mps", "1000", "--camera-hz", "5"});
  testing::GoalRecorder recorder(config.topics.goal);
  RosRobot robot(cell.config);
  const Eigen::AlignedBox3d box = config.workspace;
  const ArmKinematics& arm = robot.gate().arm();
  std::mt19937_64 rng(20261213);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> gauss(0.0, 1.0);
  const Eigen::Vector3d margin(0.4, 0.4, 0.4);
  int accepted = 0, outside = 0, outside_accepted = 0;
  const auto start = Clock::now();
  for (int i = 0; i < 10000; ++i) {
    // Eye anywhere in the box grown by 0.4 m; half look at the target, half any orientation.
    Eigen::Vector3d eye;
    for (int a = 0; a < 3; ++a) {
      eye[a] = box.min()[a] - margin[a] + unit(rng) * (box.sizes()[a] + 2 * margin[a]);
    }
    CameraPose pose;
    if (i % 2 == 0) {
      pose = CameraPose::LookAt(eye,
                                config.target + Eigen::Vector3d(gauss(rng), gauss(rng), 0) * 0.05);
    } else {
      pose.camera_to_world =
          Eigen::Translation3d(eye) *
          Eigen::Quaterniond(
              Eigen::Vector4d(gauss(rng), gauss(rng), gauss(rng), gauss(rng)).normalized());
    }
    const Eigen::Isometry3d flange = pose.camera_to_world * config.flange_to_camera.inverse();
    const Eigen::Isometry3d tcp = flange * arm.flange_to_tcp();
    const bool inside = box.contains(flange.translation()) && box.contains(tcp.translation());
    const MotionResult moved = robot.MoveCameraTo(pose);
    accepted += moved.ok ? 1 : 0;
    outside += inside ? 0 : 1;
    if (!inside && moved.ok) ++outside_accepted;
    if (moved.ok != robot.CameraPoseReachable(pose))
      ADD_FAILURE() << "gate and motion disagree at " << i;
  }
  const double elapsed = Seconds(start, Clock::now());
  // Everything published has arrived once the counts agree.
  const auto deadline = Clock::now() + std::chrono::seconds(10);
  while (static_cast<int64_t>(recorder.count()) < robot.status().goals_published &&
         Clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  const auto goals = recorder.goals();
  std::printf(
      "10000 candidates in %.1f s: %d outside the box, %d accepted and published, %zu goals seen\n",
      elapsed, outside, accepted, goals.size());
  EXPECT_EQ(outside_accepted, 0);
  EXPECT_GT(outside, 1000);  // the property was exercised...
  EXPECT_GT(accepted, 100);  // ...and so was publishing
  EXPECT_EQ(static_cast<int64_t>(goals.size()), robot.status().goals_published);
  EXPECT_EQ(static_cast<int>(goals.size()), accepted);
  for (const auto& goal_in_base : goals) {
    const Eigen::Isometry3d flange = config.base_to_world * goal_in_base;
    const Eigen::Isometry3d tcp = flange * arm.flange_to_tcp();
    ASSERT_TRUE(box.contains(flange.translation()));
    ASSERT_TRUE(box.contains(tcp.translation()));
    ASSERT_FALSE(arm.SolveFlange(flange).empty());
  }
}

TEST(RosRobot, StopCancelsMotionAndRefusesMoreUntilResume) {
  Cell cell(FastConfig(), {"--speed-mps", "0.02"});  // 2 cm/s: a move takes seconds
  RosRobot robot(cell.config);
  const CameraPose start = robot.camera().Capture().pose;
  const CameraPose far = CameraPose::LookAt(cell.config.target + Eigen::Vector3d(-0.25, 0.15, 0.3),
                                            cell.config.target);
  Clock::time_point stop_at;
  std::thread stopper([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    stop_at = Clock::now();
    robot.Stop();
  });
  const MotionResult moved = robot.MoveCameraTo(far);
  const auto returned = Clock::now();
  stopper.join();
  EXPECT_FALSE(moved.ok);
  EXPECT_NE(moved.message.find("STOP"), std::string::npos) << moved.message;
  EXPECT_LT(Seconds(stop_at, returned), 0.05);
  const int64_t goals = robot.status().goals_published;
  EXPECT_FALSE(robot.MoveCameraTo(far).ok);
  EXPECT_EQ(robot.status().goals_published, goals);
  // The node halted: the arm never arrives at the cancelled goal.
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  robot.Resume();
  const Frame after = robot.camera().Capture();
  EXPECT_GT((after.pose.position() - far.position()).norm(), 0.1);
  EXPECT_LT((after.pose.position() - start.position()).norm(), 0.01);
  EXPECT_EQ(robot.status().state, InterlockState::kClear);
}

TEST(RosRobot, DryRunSendsOnlyConfirmedMotions) {
  RosRobotConfig config = FastConfig();
  config.dry_run = true;
  Cell cell(config);
  RosRobot robot(cell.config);
  const CameraPose view =
      CameraPose::LookAt(config.target + Eigen::Vector3d(-0.25, 0.0, 0.3), config.target);
  MotionResult moved = robot.MoveCameraTo(view);  // no hook: nothing can confirm
  EXPECT_FALSE(moved.ok);
  EXPECT_NE(moved.message.find("dry run"), std::string::npos);
  std::vector<MotionPreview> previews;
  bool answer = false;
  robot.set_preview_hook([&](const MotionPreview& p) {
    previews.push_back(p);
    return answer;
  });
  EXPECT_FALSE(robot.MoveCameraTo(view).ok);
  EXPECT_EQ(robot.status().goals_published, 0);
  answer = true;
  EXPECT_TRUE(robot.MoveCameraTo(view).ok);
  EXPECT_EQ(robot.status().goals_published, 1);
  ASSERT_EQ(previews.size(), 2u);
  ASSERT_EQ(previews[1].poses.size(), 1u);
  EXPECT_EQ(previews[1].poses[0].label, "viewpoint");
  // The previewed joints place the camera where the motion goes.
  const ArmKinematics& arm = robot.gate().arm();
  const Eigen::Isometry3d flange =
      arm.Forward(previews[1].poses[0].joints) * arm.flange_to_tcp().inverse();
  EXPECT_LT(((flange * config.flange_to_camera).translation() - view.position()).norm(), 1e-6);
}

// The real robot executes the planar pose the simulated arm executes (docs/method.md §1): its dry
// run previews the same pre-grasp, grasp and lift TCP poses for the same world grasp.
TEST(RosRobot, DryRunPreviewsTheSimulatedArmsGraspPoses) {
  RosRobotConfig config = FastConfig();
  config.dry_run = true;
  Cell cell(config);
  RosRobot robot(cell.config);
  std::vector<MotionPreview> previews;
  robot.set_preview_hook([&](const MotionPreview& p) {
    previews.push_back(p);
    return false;  // declined: nothing moves
  });
  WorldGrasp grasp;
  grasp.centre = config.target + Eigen::Vector3d(0.01, -0.02, 0.0);
  grasp.closing_axis = Eigen::Vector3d(1, 1, 0).normalized();
  grasp.opening_m = 0.03;
  const GraspOutcome outcome = robot.ExecuteGrasp(grasp);
  EXPECT_FALSE(outcome.attempted);
  EXPECT_NE(outcome.message.find("declined"), std::string::npos) << outcome.message;
  ASSERT_EQ(previews.size(), 1u);
  ASSERT_EQ(previews[0].poses.size(), 3u);
  sim::SimScene scene;
  const sim::SimRobot simulated(scene);
  const auto planned = simulated.PlannedPoses(grasp);
  ASSERT_TRUE(planned.has_value());
  const Eigen::Isometry3d* expected[] = {&planned->pre_grasp, &planned->grasp, &planned->lift};
  const char* labels[] = {"pre-grasp", "grasp", "lift"};
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(previews[0].poses[i].label, labels[i]);
    EXPECT_LT((previews[0].poses[i].tcp_in_world.matrix() - expected[i]->matrix()).norm(), 1e-9)
        << labels[i];
  }
  EXPECT_NEAR(planned->grasp.linear().col(2).z(), -1.0, 1e-12);  // straight down
}

TEST(RosRobot, JointStateFeedbackAndMillimetreDepth) {
  RosRobotConfig config = FastConfig();
  config.feedback = FeedbackKind::kJointState;
  Cell cell(config, {"--depth-encoding", "16UC1"});
  RosRobot robot(cell.config);
  const CameraPose view =
      CameraPose::LookAt(config.target + Eigen::Vector3d(-0.25, 0.05, 0.3), config.target);
  ASSERT_TRUE(robot.MoveCameraTo(view).ok);
  const Frame frame = robot.camera().Capture();
  EXPECT_LT((frame.pose.position() - view.position()).norm(), 0.003);
  ASSERT_EQ(frame.depth.type(), CV_32FC1);
  const float centre = frame.depth.at<float>(240, 320);
  EXPECT_GT(centre, 0.2f);
  EXPECT_LT(centre, 0.8f);
  // 16UC1 carries whole millimetres.
  EXPECT_NEAR(centre * 1000.0f, std::round(centre * 1000.0f), 1e-3);
  EXPECT_EQ(frame.intrinsics.width, 640);
}

}  // namespace
}  // namespace eta::ros1
