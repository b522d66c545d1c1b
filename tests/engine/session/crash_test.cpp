// Crash safety: a child process appends steps until it is SIGKILLed at a random moment; the
// session must then open, every completed step must be intact and equal to what was written, and
// at most the step in flight may be missing. Repeated over several seeds, image sizes and both
// durability modes, resuming the same session after every kill.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <random>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "engine/core/error.hpp"
#include "engine/core/files.hpp"
#include "engine/session/session.hpp"
#include "tests/engine/session/step_fixture.hpp"

namespace eta {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

struct Child {
  pid_t pid = -1;
  int report_fd = -1;
};

Child Spawn(const fs::path& dir, std::uint64_t seed, int width, int height, bool durable,
            int max_steps) {
  int fds[2];
  if (::pipe(fds) != 0) throw std::runtime_error("pipe failed");
  ::fcntl(fds[0], F_SETFD, FD_CLOEXEC);
  const std::vector<std::string> args = {ETA_SESSION_CRASH_WRITER, dir.string(),
                                         std::to_string(seed),     std::to_string(width),
                                         std::to_string(height),   durable ? "1" : "0",
                                         std::to_string(fds[1]),   std::to_string(max_steps)};
  std::vector<char*> argv;
  for (const auto& arg : args) argv.push_back(const_cast<char*>(arg.c_str()));
  argv.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  ::close(fds[1]);
  return {pid, fds[0]};
}

// Reads whatever complete 4-byte reports are available, waiting at most `timeout_ms`.
void ReadReports(int fd, int timeout_ms, std::vector<int>& reports, std::string& partial) {
  pollfd p{fd, POLLIN, 0};
  while (::poll(&p, 1, timeout_ms) > 0) {
    char buffer[256];
    const ssize_t n = ::read(fd, buffer, sizeof(buffer));
    if (n <= 0) break;
    partial.append(buffer, static_cast<size_t>(n));
    while (partial.size() >= 4) {
      std::int32_t value;
      std::memcpy(&value, partial.data(), 4);
      reports.push_back(value);
      partial.erase(0, 4);
    }
    timeout_ms = 0;
  }
}

struct Config {
  std::uint64_t seed;
  int width;
  int height;
  bool durable;
};

std::string Describe(const Config& c) {
  return "seed " + std::to_string(c.seed) + ", " + std::to_string(c.width) + "x" +
         std::to_string(c.height) + (c.durable ? ", durable" : ", no fsync");
}

TEST(SessionCrash, SigkillAtRandomPointsLosesAtMostTheStepInFlight) {
  // Small images give many kills per second; 640x480 is the real size.
  const std::vector<Config> configs = {{101, 96, 72, false},   {102, 96, 72, false},
                                       {103, 96, 72, true},    {104, 320, 240, false},
                                       {105, 640, 480, false}, {106, 640, 480, true}};
  constexpr int kRounds = 10;
  constexpr int kMaxSteps = 80;
  const fs::path root =
      fs::temp_directory_path() / ("eta_session_crash_" + std::to_string(::getpid()));
  fs::remove_all(root);
  int kills = 0, recovered_total = 0, temporaries_total = 0, lost_in_flight = 0;

  for (const Config& config : configs) {
    SCOPED_TRACE(Describe(config));
    const fs::path dir = root / std::to_string(config.seed);
    SessionInfo info;
    info.seed = config.seed;
    info.settings = {{"crash_test", true}};
    SessionWriter::Create(dir, info);  // the child resumes it every round

    // How long one step takes here, so kill times spread over whole steps.
    double step_ms = 0.0;
    {
      SessionWriter scratch = SessionWriter::Create(
          root / ("scratch" + std::to_string(config.seed)), info, {.durable = config.durable});
      const auto start = Clock::now();
      for (int i = 0; i < 3; ++i)
        scratch.AppendStep(testing::MakeStep(1, i, config.width, config.height));
      step_ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count() / 3.0;
    }
    std::mt19937_64 rng(config.seed);
    int known_complete = 0;  // steps 0..known_complete-1 were reported complete (or verified)
    int verified = 0;
    for (int round = 0; round < kRounds; ++round) {
      SCOPED_TRACE("round " + std::to_string(round));
      const Child child =
          Spawn(dir, config.seed, config.width, config.height, config.durable, kMaxSteps);
      std::vector<int> reports;
      std::string partial;
      if (round % 3 == 0) {
        // Anywhere from process start-up through resume and the first steps.
        std::uniform_real_distribution<double> delay(0.0, 40.0 + 2.0 * step_ms);
        std::this_thread::sleep_for(std::chrono::duration<double, std::milli>(delay(rng)));
      } else {
        // Somewhere inside a later step: after the first report, 0..4 steps' time.
        ReadReports(child.report_fd, 5000, reports, partial);
        std::uniform_real_distribution<double> delay(0.0, 4.0 * step_ms);
        std::this_thread::sleep_for(std::chrono::duration<double, std::milli>(delay(rng)));
      }
      ::kill(child.pid, SIGKILL);
      int status = 0;
      ::waitpid(child.pid, &status, 0);
      ReadReports(child.report_fd, 100, reports, partial);
      ::close(child.report_fd);
      ASSERT_TRUE(WIFSIGNALED(status) || (WIFEXITED(status) && WEXITSTATUS(status) == 0))
          << "crash writer failed with exit code " << WEXITSTATUS(status);
      if (WIFSIGNALED(status)) ++kills;
      EXPECT_TRUE(partial.empty()) << "half a report: pipe writes are atomic";
      for (size_t i = 0; i < reports.size(); ++i) {
        EXPECT_EQ(reports[i], known_complete + static_cast<int>(i)) << "indices continue";
      }
      known_complete += static_cast<int>(reports.size());

      const SessionReader reader = SessionReader::Open(dir);  // must open after any kill
      const int count = static_cast<int>(reader.steps().size());
      for (int i = 0; i < count; ++i) ASSERT_EQ(reader.steps()[i].index, i) << "no gaps";
      EXPECT_GE(count, known_complete) << "a completed step is missing";
      EXPECT_LE(count, known_complete + 1) << "more than the step in flight appeared";
      if (count == known_complete && WIFSIGNALED(status)) ++lost_in_flight;
      // AppendStep returns after the manifest write, and a writer's manifest lists every step it
      // knows (recovered ones included): nothing up to this round's last report may be recovered.
      // (A step recovered in an earlier round may still be, if this child died in Resume.)
      const int last_reported = reports.empty() ? -1 : reports.back();
      for (int index : reader.recovered()) {
        EXPECT_GT(index, last_reported) << "a step reported complete was not in the manifest";
      }
      recovered_total += static_cast<int>(reader.recovered().size());
      for (const auto& entry : reader.ignored()) {
        EXPECT_NE(entry.reason.find("unfinished"), std::string::npos)
            << entry.path << ": " << entry.reason;
        ++temporaries_total;
      }
      for (int i = verified; i < count; ++i) {
        const StepData read = reader.LoadStep(i);
        ASSERT_EQ(
            testing::DiffStep(testing::MakeStep(config.seed, i, config.width, config.height), read),
            "")
            << "step " << i;
      }
      // Annotations land after their step; each file is whole or absent.
      for (int step : reader.AnnotatedSteps()) {
        const auto annotations = reader.LoadAnnotations(step);
        ASSERT_EQ(annotations.size(), 1u);
        const auto expected = testing::MakeAnnotation(config.seed, step);
        const auto& got = annotations.at("sim");
        ASSERT_EQ(got.size(), expected.size()) << "annotation of step " << step;
        for (size_t r = 0; r < got.size(); ++r) {
          for (int k = 0; k < 4; ++k) EXPECT_EQ(got[r].corners[k], expected[r].corners[k]);
        }
      }
      verified = count;
      known_complete = count;
      if (count >= kMaxSteps) break;
    }
    // Every step, once more, after all the resumes.
    const SessionReader final_reader = SessionReader::Open(dir);
    for (const auto& entry : final_reader.steps()) {
      ASSERT_EQ(testing::DiffStep(
                    testing::MakeStep(config.seed, entry.index, config.width, config.height),
                    final_reader.LoadStep(entry.index)),
                "")
          << "step " << entry.index;
    }
    std::printf("[ crash ] %s: %zu steps after %d rounds, %.1f ms per step\n",
                Describe(config).c_str(), final_reader.steps().size(), kRounds, step_ms);
  }
  std::printf(
      "[ crash ] %d kills; %d steps recovered from disk (killed between step rename and "
      "manifest), %d unfinished temporaries ignored, %d kills lost the step in flight\n",
      kills, recovered_total, temporaries_total, lost_in_flight);
  EXPECT_GE(kills, static_cast<int>(configs.size()) * kRounds / 2);
  fs::remove_all(root);
}

}  // namespace
}  // namespace eta
