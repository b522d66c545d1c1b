#include "app/args.hpp"

#include <stdexcept>

#include "engine/core/error.hpp"

namespace eta::app {

Args::Args(std::string command, std::vector<std::string> tokens)
    : command_(std::move(command)), tokens_(std::move(tokens)), used_(tokens_.size(), false) {}

bool Args::Flag(const std::string& name) {
  bool found = false;
  for (size_t i = 0; i < tokens_.size(); ++i) {
    if (!used_[i] && tokens_[i] == name) used_[i] = found = true;
  }
  return found;
}

std::optional<std::string> Args::Value(const std::string& name) {
  std::optional<std::string> value;
  for (size_t i = 0; i < tokens_.size(); ++i) {
    if (used_[i]) continue;
    if (tokens_[i] == name) {
      if (i + 1 >= tokens_.size()) Fail(ErrorKind::kInvalid, command_, name + " needs a value");
      used_[i] = used_[i + 1] = true;
      value = tokens_[i + 1];
      ++i;
    } else if (tokens_[i].rfind(name + "=", 0) == 0) {
      used_[i] = true;
      value = tokens_[i].substr(name.size() + 1);
    }
  }
  return value;
}

std::string Args::Require(const std::string& name) {
  auto value = Value(name);
  if (!value) Fail(ErrorKind::kInvalid, command_, name + " is required (see --help)");
  return *value;
}

std::string Args::ValueOr(const std::string& name, const std::string& fallback) {
  return Value(name).value_or(fallback);
}

int Args::Int(const std::string& name, int fallback) {
  const auto value = Value(name);
  if (!value) return fallback;
  try {
    size_t end = 0;
    const int parsed = std::stoi(*value, &end);
    if (end == value->size()) return parsed;
  } catch (const std::exception&) {
  }
  Fail(ErrorKind::kInvalid, command_, name + " expects an integer, got '" + *value + "'");
}

double Args::Double(const std::string& name, double fallback) {
  const auto value = Value(name);
  if (!value) return fallback;
  try {
    size_t end = 0;
    const double parsed = std::stod(*value, &end);
    if (end == value->size()) return parsed;
  } catch (const std::exception&) {
  }
  Fail(ErrorKind::kInvalid, command_, name + " expects a number, got '" + *value + "'");
}

std::vector<std::string> Args::Positionals() {
  std::vector<std::string> words;
  for (size_t i = 0; i < tokens_.size(); ++i) {
    if (!used_[i] && tokens_[i].rfind("--", 0) != 0) {
      used_[i] = true;
      words.push_back(tokens_[i]);
    }
  }
  return words;
}

void Args::Finish() const {
  for (size_t i = 0; i < tokens_.size(); ++i) {
    if (!used_[i]) {
      Fail(ErrorKind::kInvalid, command_, "unknown argument '" + tokens_[i] + "' (see eta " +
                                              command_ + " --help)");
    }
  }
}

}  // namespace eta::app
