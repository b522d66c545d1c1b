#include "engine/dataset/rectangles.hpp"

#include <charconv>
#include <cmath>
#include <numbers>
#include <string>

#include "engine/core/error.hpp"
#include "engine/core/files.hpp"

namespace eta {
namespace {

// Splits into lines (accepting \n and \r\n); trailing empty lines are dropped, so a final newline
// or a blank line at the end is not a truncated record.
std::vector<std::string_view> Lines(std::string_view text) {
  std::vector<std::string_view> lines;
  size_t start = 0;
  while (start <= text.size()) {
    size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(start, end - start);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    lines.push_back(line);
    start = end + 1;
  }
  while (!lines.empty() && lines.back().find_first_not_of(" \t") == std::string_view::npos) {
    lines.pop_back();
  }
  return lines;
}

std::string At(std::string_view where, size_t line_index) {
  return std::string(where) + ":" + std::to_string(line_index + 1);
}

// Parses a whole token as a double; accepts "nan"/"NaN" (Cornell files contain them).
bool ParseNumber(std::string_view token, double& value) {
  if (token.empty()) return false;
  std::string lowered(token);
  for (char& c : lowered) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (lowered == "nan" || lowered == "-nan" || lowered == "+nan") {
    value = std::nan("");
    return true;
  }
  const char* begin = token.data();
  if (*begin == '+') ++begin;
  const auto [ptr, ec] = std::from_chars(begin, token.data() + token.size(), value);
  return ec == std::errc() && ptr == token.data() + token.size();
}

std::vector<std::string_view> Split(std::string_view line, std::string_view separators) {
  std::vector<std::string_view> tokens;
  size_t start = 0;
  while (start < line.size()) {
    const size_t end = line.find_first_of(separators, start);
    const size_t stop = end == std::string_view::npos ? line.size() : end;
    if (stop > start) tokens.push_back(line.substr(start, stop - start));
    if (end == std::string_view::npos) break;
    start = end + 1;
  }
  return tokens;
}

std::string Shortest(double value) {
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  return std::string(buffer, result.ptr);
}

}  // namespace

std::vector<GraspRectangle> ParseCornellRectangles(std::string_view text, std::string_view where) {
  const std::vector<std::string_view> lines = Lines(text);
  if (lines.size() % 4 != 0) {
    Fail(ErrorKind::kParse, At(where, lines.size() - 1),
         "truncated: " + std::to_string(lines.size()) +
             " lines, expected four \"x y\" lines per rectangle");
  }
  std::vector<GraspRectangle> rectangles;
  for (size_t first = 0; first < lines.size(); first += 4) {
    GraspRectangle rectangle;
    bool has_nan = false;
    for (size_t k = 0; k < 4; ++k) {
      const size_t index = first + k;
      const auto tokens = Split(lines[index], " \t");
      double x = 0.0, y = 0.0;
      if (tokens.size() != 2 || !ParseNumber(tokens[0], x) || !ParseNumber(tokens[1], y)) {
        Fail(ErrorKind::kParse, At(where, index),
             "expected two numbers \"x y\", got \"" + std::string(lines[index]) + "\"");
      }
      if (std::isinf(x) || std::isinf(y)) {
        Fail(ErrorKind::kParse, At(where, index), "infinite coordinate");
      }
      has_nan = has_nan || std::isnan(x) || std::isnan(y);
      rectangle.corners[k] = Eigen::Vector2d(x, y);
    }
    if (!has_nan) rectangles.push_back(rectangle);
  }
  return rectangles;
}

std::vector<GraspRectangle> ReadCornellRectangles(const std::filesystem::path& path) {
  return ParseCornellRectangles(ReadFile(path), path.string());
}

std::string FormatCornellRectangles(const std::vector<GraspRectangle>& rectangles) {
  std::string text;
  for (const auto& rectangle : rectangles) {
    for (const auto& corner : rectangle.corners) {
      if (!corner.allFinite()) {
        Fail(ErrorKind::kInvalid, "Cornell rectangle", "corner coordinates must be finite");
      }
      text += Shortest(corner.x()) + " " + Shortest(corner.y()) + "\n";
    }
  }
  return text;
}

void WriteCornellRectangles(const std::filesystem::path& path,
                            const std::vector<GraspRectangle>& rectangles) {
  WriteFileAtomic(path, FormatCornellRectangles(rectangles));
}

std::vector<JacquardGrasp> ParseJacquardGrasps(std::string_view text, std::string_view where) {
  std::vector<JacquardGrasp> grasps;
  const std::vector<std::string_view> lines = Lines(text);
  for (size_t index = 0; index < lines.size(); ++index) {
    const auto tokens = Split(lines[index], ";");
    double values[5];
    bool ok = tokens.size() == 5;
    for (size_t k = 0; ok && k < 5; ++k) {
      std::string_view token = tokens[k];
      while (!token.empty() && (token.front() == ' ' || token.front() == '\t'))
        token.remove_prefix(1);
      while (!token.empty() && (token.back() == ' ' || token.back() == '\t'))
        token.remove_suffix(1);
      ok = ParseNumber(token, values[k]);
    }
    if (!ok) {
      Fail(
          ErrorKind::kParse, At(where, index),
          "expected \"x;y;theta_deg;opening;jaw_size\", got \"" + std::string(lines[index]) + "\"");
    }
    for (double v : values) {
      if (!std::isfinite(v)) Fail(ErrorKind::kInvalid, At(where, index), "non-finite value");
    }
    if (values[3] < 0.0 || values[4] < 0.0) {
      Fail(ErrorKind::kInvalid, At(where, index), "opening and jaw size must be >= 0");
    }
    grasps.push_back({values[0], values[1], values[2], values[3], values[4]});
  }
  return grasps;
}

std::vector<JacquardGrasp> ReadJacquardGrasps(const std::filesystem::path& path) {
  return ParseJacquardGrasps(ReadFile(path), path.string());
}

std::string FormatJacquardGrasps(const std::vector<JacquardGrasp>& grasps) {
  std::string text;
  for (const auto& g : grasps) {
    for (double v : {g.x, g.y, g.theta_deg, g.opening, g.jaw}) {
      if (!std::isfinite(v)) Fail(ErrorKind::kInvalid, "Jacquard grasp", "values must be finite");
    }
    text += Shortest(g.x) + ";" + Shortest(g.y) + ";" + Shortest(g.theta_deg) + ";" +
            Shortest(g.opening) + ";" + Shortest(g.jaw) + "\n";
  }
  return text;
}

void WriteJacquardGrasps(const std::filesystem::path& path,
                         const std::vector<JacquardGrasp>& grasps) {
  WriteFileAtomic(path, FormatJacquardGrasps(grasps));
}

ImageGrasp ToImageGrasp(const JacquardGrasp& g) {
  ImageGrasp out;
  out.x = g.x;
  out.y = g.y;
  out.width = g.opening;
  out.jaw = g.jaw;
  out.angle = WrapGraspAngle(-g.theta_deg * std::numbers::pi / 180.0);
  out.quality = 1.0;
  return out;
}

JacquardGrasp ToJacquardGrasp(const ImageGrasp& g) {
  return {g.x, g.y, -g.angle * 180.0 / std::numbers::pi, g.width, g.JawSize()};
}

}  // namespace eta
