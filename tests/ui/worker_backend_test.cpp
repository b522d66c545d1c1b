// The workbench's backend switch: the worker drives whichever robot is active, a real robot's
// dry-run motions wait for the operator (answered from the UI thread while the worker is blocked
// inside the step), STOP declines and halts, and quitting never hangs on a pending confirmation.
//
// The "real" robot here is a stand-in with the ROS backend's operator contract — ask before every
// motion, refuse everything after STOP until resume — around a second simulated cell, so the
// switch is tested without a ROS master; the ROS backend itself is tested in tests/sim/real_robot.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <thread>

#include "engine/assess/reachability.hpp"
#include "engine/core/error.hpp"
#include "tests/support/golden.hpp"
#include "ui/sim_worker.hpp"

namespace eta::ui {
namespace {

using Clock = std::chrono::steady_clock;

class StandInRealRobot final : public Robot {
 public:
  explicit StandInRealRobot(Robot& cell) : cell_(cell) {}
  std::string name() const override { return "stand-in real robot"; }
  double max_opening_m() const override { return cell_.max_opening_m(); }
  bool CameraPoseReachable(const CameraPose& pose) const override {
    return cell_.CameraPoseReachable(pose);
  }
  GraspMotion grasp_motion() const override { return cell_.grasp_motion(); }
  bool GraspReachable(const WorldGrasp& grasp) const override {
    return cell_.GraspReachable(grasp);
  }
  MotionResult MoveCameraTo(const CameraPose& pose) override {
    if (const auto refused = Gate("move camera to a viewpoint")) return *refused;
    return cell_.MoveCameraTo(pose);
  }
  GraspOutcome ExecuteGrasp(const WorldGrasp& grasp) override {
    if (const auto refused = Gate("grasp")) {
      GraspOutcome outcome;
      outcome.message = refused->message;
      return outcome;
    }
    return cell_.ExecuteGrasp(grasp);
  }
  MotionResult Home() override {
    if (const auto refused = Gate("home")) return *refused;
    return cell_.Home();
  }
  Camera& camera() override { return cell_.camera(); }

  std::atomic<bool> stopped{false};
  std::atomic<int> asked{0};
  std::function<bool(const std::string&)> ask;

 private:
  std::optional<MotionResult> Gate(const std::string& what) {
    if (stopped) return MotionResult{false, "stopped by user (STOP)"};
    ++asked;
    if (ask && !ask("dry run: " + what)) return MotionResult{false, "declined by the operator"};
    return std::nullopt;
  }
  Robot& cell_;
};

struct StandInCell {
  std::unique_ptr<sim::MeshLibrary> meshes = std::make_unique<sim::MeshLibrary>();
  std::unique_ptr<sim::Scenario> scenario;
  std::unique_ptr<StandInRealRobot> robot;
};

WorkerOptions OptionsWithStandIn(const sim::ObjectCatalogue& catalogue,
                                 std::shared_ptr<StandInRealRobot*> built) {
  WorkerOptions options;
  options.weights = testing::TestGgcnnWeights();
  options.auto_adapt = false;
  options.evaluate = false;
  options.real_robot = [&catalogue, built](sim::Scenario& twin) {
    auto cell = std::make_shared<StandInCell>();
    sim::ScenarioSettings settings = twin.settings();
    cell->scenario = std::make_unique<sim::Scenario>(catalogue, *cell->meshes, settings);
    cell->robot = std::make_unique<StandInRealRobot>(cell->scenario->robot());
    StandInRealRobot* robot = cell->robot.get();
    *built = robot;
    RobotBinding binding;
    binding.robot = robot;
    binding.reachability = std::make_shared<IkReachability>(cell->scenario->robot().arm(),
                                                            cell->scenario->robot().grasp_motion());
    binding.target = cell->scenario->ObjectCentre();
    OperatorControls controls;
    controls.stop = [robot] { robot->stopped = true; };
    controls.resume = [robot] { robot->stopped = false; };
    controls.status = [robot] { return std::string(robot->stopped ? "STOPPED" : "clear"); };
    controls.set_confirmation = [robot](std::function<bool(const std::string&)> ask) {
      robot->ask = std::move(ask);
    };
    binding.controls = controls;
    binding.owned = cell;
    return binding;
  };
  return options;
}

// Waits until `predicate(snapshot)` holds; false on timeout.
template <typename Predicate>
bool WaitFor(const SimWorker& worker, Predicate predicate, double seconds) {
  const auto deadline = Clock::now() + std::chrono::duration<double>(seconds);
  while (Clock::now() < deadline) {
    if (predicate(*worker.Latest())) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return false;
}

void SwitchBackend(SimWorker& worker, bool real) {
  WorkerCommand command = WorkerCommand::Of(WorkerCommand::Kind::kSetBackend);
  command.flag = real;
  worker.Post(command);
}

void WaitIdle(const SimWorker& worker, double seconds) {
  const auto deadline = Clock::now() + std::chrono::duration<double>(seconds);
  while (worker.Busy() && Clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
}

// A mug scene whose worker can switch to the stand-in real robot (`built` points at it once made).
class WorkerBackend : public ::testing::Test {
 protected:
  void SetUp() override {
    options = OptionsWithStandIn(catalogue, built);
    if (options.weights.empty()) GTEST_SKIP() << "no GG-CNN weights";
    scenario.object = "mug";
  }

  const sim::ObjectCatalogue catalogue = sim::ObjectCatalogue::Load(sim::DefaultCataloguePath());
  std::shared_ptr<StandInRealRobot*> built = std::make_shared<StandInRealRobot*>(nullptr);
  WorkerOptions options;
  sim::ScenarioSettings scenario;
};

TEST_F(WorkerBackend, RealRobotMotionsWaitForTheOperatorAndStopHalts) {
  SimWorker worker(catalogue, scenario, options);
  WaitIdle(worker, 120);
  ASSERT_TRUE(worker.Latest()->real_robot_available);
  ASSERT_FALSE(worker.Latest()->real_robot_active);
  EXPECT_EQ(worker.RobotStatus(), "");  // nothing built yet

  SwitchBackend(worker, true);
  WaitIdle(worker, 120);
  auto snapshot = worker.Latest();
  ASSERT_TRUE(snapshot->error.empty()) << snapshot->error;
  ASSERT_TRUE(snapshot->real_robot_active);
  EXPECT_EQ(snapshot->backend, "stand-in real robot");
  ASSERT_NE(*built, nullptr);
  EXPECT_EQ(worker.RobotStatus(), "clear");

  // A step moves the camera: the worker blocks until the operator answers. Decline it.
  worker.Post(WorkerCommand::Of(WorkerCommand::Kind::kStep));
  ASSERT_TRUE(WaitFor(
      worker, [](const WorkbenchSnapshot& s) { return !s.confirmation.empty(); }, 60));
  EXPECT_NE(worker.Latest()->confirmation.find("move camera"), std::string::npos);
  EXPECT_TRUE(worker.Busy());
  worker.AnswerConfirmation(false);
  WaitIdle(worker, 60);
  snapshot = worker.Latest();
  EXPECT_TRUE(snapshot->confirmation.empty());
  EXPECT_TRUE(snapshot->step_scores.empty()) << "a declined motion captures nothing";
  ASSERT_EQ(snapshot->visited.size(), 1u);  // the viewpoint was tried and skipped

  // The next step: send it; the view is captured and assessed by the real robot's loop.
  worker.Post(WorkerCommand::Of(WorkerCommand::Kind::kStep));
  ASSERT_TRUE(WaitFor(
      worker, [](const WorkbenchSnapshot& s) { return !s.confirmation.empty(); }, 60));
  worker.AnswerConfirmation(true);
  WaitIdle(worker, 60);
  snapshot = worker.Latest();
  ASSERT_TRUE(snapshot->error.empty()) << snapshot->error;
  EXPECT_EQ(snapshot->step_scores.size(), 1u);
  EXPECT_FALSE(snapshot->rgb.empty());
  const int asked_before_stop = (*built)->asked;

  // STOP: later motions are refused without asking; resume clears it.
  worker.StopRobot();
  EXPECT_EQ(worker.RobotStatus(), "STOPPED");
  worker.Post(WorkerCommand::Of(WorkerCommand::Kind::kStep));
  WaitIdle(worker, 60);
  EXPECT_EQ((*built)->asked, asked_before_stop);
  EXPECT_EQ(worker.Latest()->step_scores.size(), 1u);
  worker.ResumeRobot();
  EXPECT_EQ(worker.RobotStatus(), "clear");

  // Back to the simulated robot: no confirmation is asked for.
  SwitchBackend(worker, false);
  worker.Post(WorkerCommand::Of(WorkerCommand::Kind::kStep));
  WaitIdle(worker, 60);
  snapshot = worker.Latest();
  ASSERT_TRUE(snapshot->error.empty()) << snapshot->error;
  EXPECT_FALSE(snapshot->real_robot_active);
  EXPECT_EQ(snapshot->backend, "simulated (Bullet)");
  EXPECT_EQ(snapshot->step_scores.size(), 1u);
  EXPECT_EQ((*built)->asked, asked_before_stop);
}

// The simulator's ground truth is of the simulated object: the real robot's views have none, and
// the snapshot says why (the camera view's truth toggle shows it).
TEST_F(WorkerBackend, TheRealRobotHasNoTruthAndTheSnapshotSaysSo) {
  options.evaluate = true;
  SimWorker worker(catalogue, scenario, options);
  WaitIdle(worker, 180);
  auto snapshot = worker.Latest();
  ASSERT_TRUE(snapshot->error.empty()) << snapshot->error;
  ASSERT_TRUE(snapshot->truth_available) << snapshot->truth_unavailable_reason;
  EXPECT_GT(snapshot->truth_rectangles.size(), 0u);

  SwitchBackend(worker, true);
  WaitIdle(worker, 120);
  snapshot = worker.Latest();
  ASSERT_TRUE(snapshot->real_robot_active) << snapshot->error;
  EXPECT_FALSE(snapshot->truth_available);
  EXPECT_TRUE(snapshot->truth_rectangles.empty());
  EXPECT_NE(snapshot->truth_unavailable_reason.find("real robot"), std::string::npos)
      << snapshot->truth_unavailable_reason;
  worker.Post(WorkerCommand::Of(WorkerCommand::Kind::kStep));
  ASSERT_TRUE(WaitFor(
      worker, [](const WorkbenchSnapshot& s) { return !s.confirmation.empty(); }, 60));
  worker.AnswerConfirmation(true);
  WaitIdle(worker, 60);
  snapshot = worker.Latest();
  ASSERT_EQ(snapshot->step_scores.size(), 1u) << snapshot->error;
  EXPECT_TRUE(snapshot->truth_rectangles.empty()) << "a real view never gets simulator truth";

  // Back on the simulated robot the truth returns with its next view.
  SwitchBackend(worker, false);
  worker.Post(WorkerCommand::Of(WorkerCommand::Kind::kStep));
  WaitIdle(worker, 60);
  snapshot = worker.Latest();
  ASSERT_TRUE(snapshot->error.empty()) << snapshot->error;
  EXPECT_TRUE(snapshot->truth_available);
  EXPECT_GT(snapshot->truth_rectangles.size(), 0u);
}

TEST_F(WorkerBackend, QuittingWhileAConfirmationIsPendingDoesNotHang) {
  auto worker = std::make_unique<SimWorker>(catalogue, scenario, options);
  SwitchBackend(*worker, true);
  worker->Post(WorkerCommand::Of(WorkerCommand::Kind::kStep));
  ASSERT_TRUE(WaitFor(
      *worker, [](const WorkbenchSnapshot& s) { return !s.confirmation.empty(); }, 120));
  const auto start = Clock::now();
  worker.reset();
  EXPECT_LT(std::chrono::duration<double>(Clock::now() - start).count(), 10.0);
}

TEST_F(WorkerBackend, FailingRealBackendLeavesTheSimulatedOneActive) {
  // The real backend's builder fails instead of building the stand-in.
  options.real_robot = [](sim::Scenario&) -> RobotBinding {
    Fail(ErrorKind::kResource, "ROS master", "no rosmaster at http://localhost:11311");
  };
  SimWorker worker(catalogue, scenario, options);
  SwitchBackend(worker, true);
  WaitIdle(worker, 120);
  const auto snapshot = worker.Latest();
  EXPECT_NE(snapshot->error.find("no rosmaster"), std::string::npos) << snapshot->error;
  EXPECT_FALSE(snapshot->real_robot_active);
  EXPECT_EQ(snapshot->backend, "simulated (Bullet)");
  // The simulated episode it was on is intact: the loop still steps.
  worker.Post(WorkerCommand::Of(WorkerCommand::Kind::kStep));
  WaitIdle(worker, 60);
  EXPECT_TRUE(worker.Latest()->error.empty()) << worker.Latest()->error;
  EXPECT_EQ(worker.Latest()->visited.size(), 1u);
}

}  // namespace
}  // namespace eta::ui
