#pragma once
// A small, strict command-line reader for subcommands: every flag must be consumed, so a typo is an
// error naming the flag instead of a silently ignored option.
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace eta::app {

class Args {
 public:
  Args(std::string command, std::vector<std::string> tokens);

  // `--name` present (boolean switch).
  bool Flag(const std::string& name);
  // `--name VALUE` or `--name=VALUE`.
  std::optional<std::string> Value(const std::string& name);
  std::string Require(const std::string& name);
  std::string ValueOr(const std::string& name, const std::string& fallback);
  int Int(const std::string& name, int fallback);
  double Double(const std::string& name, double fallback);
  // Remaining non-flag words, in order.
  std::vector<std::string> Positionals();
  // Throws naming the first flag that no accessor asked for.
  void Finish() const;
  const std::string& command() const { return command_; }

 private:
  std::string command_;
  std::vector<std::string> tokens_;
  std::vector<bool> used_;
};

}  // namespace eta::app
