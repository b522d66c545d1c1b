// `eta sweep` over 2 seeds x 2 methods on a few objects: through sbatch on a real single-node
// Slurm started by this fixture, and with --local-jobs; both must merge into exactly the CSV of a
// plain `eta bench table` run. Skips without root, Slurm/munge, or GG-CNN weights.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <thread>

#include "engine/core/files.hpp"
#include "engine/core/paths.hpp"
#include "tests/support/golden.hpp"

namespace eta {
namespace {
namespace fs = std::filesystem;

bool Have(const char* tool) {
  return std::system((std::string("command -v ") + tool + " >/dev/null 2>&1").c_str()) == 0;
}

int Shell(const std::string& command) { return std::system(command.c_str()); }

class SlurmSweep : public ::testing::Test {
 protected:
  void SetUp() override {
    if (::geteuid() != 0) GTEST_SKIP() << "the test cluster runs its daemons as root";
    for (const char* tool : {"slurmctld", "slurmd", "sbatch", "munged", "mungekey"}) {
      if (!Have(tool)) GTEST_SKIP() << tool << " not installed (scripts/setup installs it)";
    }
    weights_ = testing::TestGgcnnWeights();
    if (weights_.empty()) GTEST_SKIP() << "no GG-CNN weights (assets/models or ETA_SHARED_DIR)";
    root_ = fs::temp_directory_path() / ("eta_sweep_" + std::to_string(::getpid()));
    fs::remove_all(root_);
    fs::create_directories(root_);
  }
  void TearDown() override {
    if (cluster_started_) {
      Shell(std::string(ETA_SLURM_CLUSTER) + " stop '" + (root_ / "cluster").string() + "'");
    }
    if (!root_.empty() && !HasFailure()) fs::remove_all(root_);
  }

  // 2 seeds x 2 methods, 2 objects, a short fine-tune.
  std::string Flags() const {
    return " --objects 2 --methods baseline,finetune-gt --finetune-round-steps 2 "
           "--finetune-max-steps 2"
           " --finetune-views 1"
           " --weights '" +
           weights_ + "'";
  }

  std::string weights_;
  fs::path root_;
  bool cluster_started_ = false;
};

TEST_F(SlurmSweep, ArrayJobAndLocalJobsMergeIntoTheLocalRunsCsv) {
  const fs::path local = root_ / "local", slurm = root_ / "slurm", jobs = root_ / "jobs";
  ASSERT_EQ(Shell(std::string(ETA_BINARY) + " bench table --seed 0-1 --no-progress --out '" +
                  local.string() + "'" + Flags() + " > '" + root_.string() + "/local.log' 2>&1"),
            0);

  ASSERT_EQ(Shell(std::string(ETA_SLURM_CLUSTER) + " start '" + (root_ / "cluster").string() +
                  "' > '" + root_.string() + "/cluster.log' 2>&1"),
            0)
      << ReadFile(root_ / "cluster.log");
  cluster_started_ = true;
  ::setenv("SLURM_CONF", (root_ / "cluster" / "slurm.conf").c_str(), 1);

  // Dry run: scripts only.
  ASSERT_EQ(Shell(std::string(ETA_BINARY) + " sweep --seeds 0-1 --slurm --dry-run --out '" +
                  slurm.string() + "'" + Flags() + " > /dev/null"),
            0);
  EXPECT_TRUE(fs::is_regular_file(slurm / "sweep" / "array.sbatch"));
  EXPECT_NE(ReadFile(slurm / "sweep" / "array.sbatch").find("--array=0-3"), std::string::npos);
  EXPECT_FALSE(fs::exists(slurm / "units.csv"));

  ASSERT_EQ(Shell(std::string(ETA_BINARY) + " sweep --seeds 0-1 --slurm --max-parallel 2 --out '" +
                  slurm.string() + "'" + Flags() + " > '" + root_.string() + "/sweep.log' 2>&1"),
            0)
      << ReadFile(root_ / "sweep.log");
  // The merge job writes summary.csv last-but-not-least; wait for the queue to drain.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::minutes(10);
  while (std::chrono::steady_clock::now() < deadline) {
    if (fs::exists(slurm / "results.json") && Shell("test -z \"$(squeue -h 2>/dev/null)\"") == 0) {
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
  }
  ASSERT_TRUE(fs::exists(slurm / "units.csv")) << ReadFile(root_ / "sweep.log");
  for (const char* csv : {"units.csv", "objects.csv", "summary.csv"}) {
    EXPECT_EQ(ReadFile(slurm / csv), ReadFile(local / csv)) << csv;
  }

  // The same sweep as local processes; then again: every unit is found finished and skipped.
  for (int pass = 0; pass < 2; ++pass) {
    ASSERT_EQ(Shell(std::string(ETA_BINARY) + " sweep --seeds 0-1 --local-jobs 2 --out '" +
                    jobs.string() + "'" + Flags() + " > '" + root_.string() + "/jobs.log' 2>&1"),
              0)
        << ReadFile(root_ / "jobs.log");
  }
  EXPECT_NE(ReadFile(root_ / "jobs.log").find("4 unit(s), 0 to run"), std::string::npos);
  for (const char* csv : {"units.csv", "objects.csv", "summary.csv"}) {
    EXPECT_EQ(ReadFile(jobs / csv), ReadFile(local / csv)) << csv;
  }
}

}  // namespace
}  // namespace eta
