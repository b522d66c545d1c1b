// Crash safety of the real binary: `eta explore --session DIR` is SIGKILLed at random points
// (several seeds: during start-up, while a step is being written, between steps), then the session
// is reopened. It must open, every step on disk must load completely and equal the same step of
// an uninterrupted run (same seed: the loop is deterministic), and steps must be 0..n-1 with no
// gap: at most the step in flight is missing. `eta explore --resume` then completes each killed
// session into the uninterrupted run's steps.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "engine/core/error.hpp"
#include "engine/gnet/network.hpp"
#include "engine/session/session.hpp"

namespace eta {
namespace {
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

constexpr const char* kObject = "mug";

pid_t SpawnExplore(const fs::path& session, const fs::path& weights, bool resume = false) {
  std::vector<std::string> args = {
      ETA_BINARY,  "explore",        "--object",  kObject,          "--seed",       "5",
      "--weights", weights.string(), "--session", session.string(), "--no-execute", "--json"};
  if (resume) args.push_back("--resume");
  std::vector<char*> argv;
  for (const auto& arg : args) argv.push_back(const_cast<char*>(arg.c_str()));
  argv.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid == 0) {
    // Quiet child: the JSON summary is not needed here.
    const int null = ::open("/dev/null", O_WRONLY);
    ::dup2(null, STDOUT_FILENO);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  return pid;
}

int CompletedStepDirs(const fs::path& session) {
  int count = 0;
  std::error_code ec;
  for (const auto& item : fs::directory_iterator(session / "steps", ec)) {
    const std::string name = item.path().filename().string();
    if (name.find('.') == std::string::npos) ++count;
  }
  return count;
}

struct Reference {
  std::vector<nlohmann::json> summaries;
  std::vector<nlohmann::json> candidates;
  double seconds = 0.0;
};

class ExploreKill : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = fs::path(::testing::TempDir()) / "eta_explore_kill";
    fs::remove_all(root_);
    fs::create_directories(root_);
    // Untrained weights: no view reaches epsilon, so the run visits every viewpoint (most steps).
    weights_ = root_ / "weights.pt";
    GraspNetwork::Create(GnetArchitecture::kGgcnn, 1, 3).Save(weights_);
    const auto start = Clock::now();
    const pid_t pid = SpawnExplore(root_ / "reference", weights_);
    int status = 0;
    ::waitpid(pid, &status, 0);
    reference_.seconds = std::chrono::duration<double>(Clock::now() - start).count();
    ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "eta explore failed";
    const SessionReader reader = SessionReader::Open(root_ / "reference");
    for (const auto& entry : reader.steps()) {
      reference_.summaries.push_back(entry.summary);
      reference_.candidates.push_back(reader.LoadStep(entry.index).candidates);
    }
  }

  static fs::path root_;
  static fs::path weights_;
  static Reference reference_;
};
fs::path ExploreKill::root_;
fs::path ExploreKill::weights_;
Reference ExploreKill::reference_;

TEST_F(ExploreKill, KilledAtRandomPointsLosesAtMostTheStepInFlight) {
  const int total = static_cast<int>(reference_.summaries.size());
  ASSERT_GE(total, 3) << "the reference run recorded too few steps to test kills between them";
  int kills_with_steps = 0;
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    std::mt19937_64 random(seed);
    const fs::path session = root_ / ("killed_" + std::to_string(seed));
    const pid_t pid = SpawnExplore(session, weights_);
    // Seed 1 dies during start-up; the others once a random number of steps is on disk, after a
    // random part of a step's duration (so the kill lands inside a step write or between steps).
    const int after_steps = seed == 1 ? 0 : static_cast<int>(random() % total);
    const double step_seconds = reference_.seconds / (total + 2.0);
    const auto deadline = Clock::now() + std::chrono::seconds(120);
    if (after_steps > 0) {
      while (CompletedStepDirs(session) < after_steps && Clock::now() < deadline) {
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
      }
    }
    std::uniform_real_distribution<double> fraction(0.0, 1.0);
    std::this_thread::sleep_for(
        std::chrono::duration<double>(seed == 1 ? 0.05 * reference_.seconds * fraction(random)
                                                : step_seconds * fraction(random)));
    ::kill(pid, SIGKILL);
    int status = 0;
    ::waitpid(pid, &status, 0);
    const bool finished = WIFEXITED(status);  // the run may complete before the kill lands
    if (!fs::exists(session / "manifest.json")) {
      // Killed before SessionWriter::Create finished: there is no session, nothing to lose.
      EXPECT_EQ(CompletedStepDirs(session), 0);
      continue;
    }
    const SessionReader reader = SessionReader::Open(session);
    const int on_disk = static_cast<int>(reader.steps().size());
    if (!finished) {
      EXPECT_GE(on_disk, after_steps);
    }
    if (on_disk > 0) ++kills_with_steps;
    std::printf("seed %llu: killed %s after %d step dir(s) were seen; %d of %d steps on disk\n",
                static_cast<unsigned long long>(seed), finished ? "(run had finished)" : "",
                after_steps, on_disk, total);
    for (int i = 0; i < on_disk; ++i) {
      const StepEntry& entry = reader.steps()[static_cast<size_t>(i)];
      ASSERT_EQ(entry.index, i) << "a gap in the steps: an earlier step was lost";
      ASSERT_LT(i, total);
      const StepData step = reader.LoadStep(i);  // every file decodes and matches step.json
      EXPECT_FALSE(step.rgb.empty());
      EXPECT_EQ(step.depth.size(), step.rgb.size());
      EXPECT_EQ(step.summary, reference_.summaries[static_cast<size_t>(i)]) << "step " << i;
      EXPECT_EQ(step.candidates, reference_.candidates[static_cast<size_t>(i)]) << "step " << i;
    }
    // The session resumes: unfinished writes are cleaned up and steps continue after the last.
    {
      SessionWriter writer = SessionWriter::Resume(session);
      EXPECT_EQ(writer.next_step(), on_disk);
      for (const auto& ignored : writer.ignored()) {
        EXPECT_NE(ignored.reason.find("unfinished"), std::string::npos)
            << ignored.path << ": " << ignored.reason;
      }
    }
    // `eta explore --resume` finishes the run: afterwards the session equals the uninterrupted
    // one step for step (the recorded steps are run again and checked, not rewritten).
    const pid_t resumed = SpawnExplore(session, weights_, /*resume=*/true);
    ::waitpid(resumed, &status, 0);
    ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "eta explore --resume failed";
    const SessionReader completed = SessionReader::Open(session);
    ASSERT_EQ(static_cast<int>(completed.steps().size()), total);
    for (int i = 0; i < total; ++i) {
      const StepData step = completed.LoadStep(i);
      EXPECT_EQ(step.summary, reference_.summaries[static_cast<size_t>(i)]) << "step " << i;
      EXPECT_EQ(step.candidates, reference_.candidates[static_cast<size_t>(i)]) << "step " << i;
    }
  }
  EXPECT_GE(kills_with_steps, 3) << "too few kills landed while steps were being recorded";
}

}  // namespace
}  // namespace eta
