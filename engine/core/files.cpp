#include "engine/core/files.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include "engine/core/error.hpp"
#include "engine/core/limits.hpp"

namespace eta {
namespace fs = std::filesystem;

void WriteFileAtomic(const fs::path& path, std::string_view bytes) {
  std::error_code ec;
  if (path.has_parent_path()) fs::create_directories(path.parent_path(), ec);
  if (ec) Fail(ErrorKind::kIo, path.parent_path().string(), "cannot create directory: " + ec.message());
  const fs::path temp = path.string() + ".tmp." + std::to_string(::getpid());
  const int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) Fail(ErrorKind::kIo, temp.string(), std::string("cannot open: ") + std::strerror(errno));
  size_t written = 0;
  while (written < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + written, bytes.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      const std::string reason = std::strerror(errno);
      ::close(fd);
      fs::remove(temp, ec);
      Fail(ErrorKind::kIo, temp.string(), "write failed: " + reason);
    }
    written += static_cast<size_t>(n);
  }
  ::fsync(fd);
  ::close(fd);
  fs::rename(temp, path, ec);
  if (ec) {
    fs::remove(temp, ec);
    Fail(ErrorKind::kIo, path.string(), "cannot rename temporary file into place: " + ec.message());
  }
}

std::string ReadFile(const fs::path& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) Fail(ErrorKind::kNotFound, path.string(), "file does not exist");
  if (fs::is_directory(path, ec)) Fail(ErrorKind::kInvalid, path.string(), "is a directory, expected a file");
  // Refuse before reading: a file too large for memory is an error, not an allocation failure.
  const std::uintmax_t size = fs::file_size(path, ec);
  if (!ec) CheckFileBytes(size, path.string(), CurrentInputLimits());
  std::ifstream in(path, std::ios::binary);
  if (!in) Fail(ErrorKind::kIo, path.string(), "cannot open for reading");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

}  // namespace eta
