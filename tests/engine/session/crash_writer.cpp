// Child process of the crash test: resumes a session and appends steps (with an annotation on
// every third and a manifest update on every fourth) until killed, reporting each completed step
// index on a pipe as 4 bytes (a write below PIPE_BUF is atomic, so the parent never sees half).
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "engine/session/session.hpp"
#include "tests/engine/session/step_fixture.hpp"

int main(int argc, char** argv) {
  if (argc != 8) {
    std::fprintf(stderr, "usage: %s SESSION SEED WIDTH HEIGHT DURABLE(0|1) REPORT_FD MAX_STEPS\n",
                 argv[0]);
    return 2;
  }
  try {
    const std::string dir = argv[1];
    const std::uint64_t seed = std::strtoull(argv[2], nullptr, 10);
    const int width = std::atoi(argv[3]);
    const int height = std::atoi(argv[4]);
    const bool durable = std::atoi(argv[5]) != 0;
    const int report_fd = std::atoi(argv[6]);
    const int max_steps = std::atoi(argv[7]);
    eta::SessionWriter writer =
        eta::SessionWriter::Resume(dir, {.png_compression = 1, .durable = durable});
    while (writer.next_step() < max_steps) {
      const int index =
          writer.AppendStep(eta::testing::MakeStep(seed, writer.next_step(), width, height));
      if (index % 3 == 0) {
        writer.AddAnnotation(index, "sim", eta::testing::MakeAnnotation(seed, index));
      }
      if (index % 4 == 0) writer.SetObjects(nlohmann::json::array({index}));
      const std::int32_t report = index;
      if (::write(report_fd, &report, sizeof(report)) != sizeof(report)) return 4;
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "crash writer: %s\n", e.what());
    return 3;
  }
}
