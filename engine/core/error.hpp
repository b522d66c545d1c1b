#pragma once
// One exception type for every failure the workbench reports to a user. The category lets tests
// and callers tell "file missing" from "file corrupt" without parsing messages; the message always
// names the file or field and what was expected.
#include <stdexcept>
#include <string>
#include <string_view>

namespace eta {

enum class ErrorKind {
  kNotFound,     // a file, object or key that should exist does not
  kParse,        // the input exists but is malformed (truncated, wrong syntax, wrong type)
  kInvalid,      // well-formed but semantically wrong (NaN, out of range, wrong shape)
  kUnsupported,  // a newer format version or a feature this build lacks
  kResource,     // beyond a configured size limit, or a device/context unavailable
  kIo,           // the operating system refused a read or write
  kRuntime,      // anything else that went wrong while running
};

std::string_view ToString(ErrorKind kind);

class Error : public std::runtime_error {
 public:
  Error(ErrorKind kind, std::string message);
  ErrorKind kind() const { return kind_; }

 private:
  ErrorKind kind_;
};

// Convenience: throws Error(kind, "<where>: <what>").
[[noreturn]] void Fail(ErrorKind kind, std::string_view where, std::string_view what);

}  // namespace eta
