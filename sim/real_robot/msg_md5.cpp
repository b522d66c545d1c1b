#include "sim/real_robot/msg_md5.hpp"

#include <array>
#include <cmath>
#include <cstdint>
#include <set>
#include <sstream>
#include <vector>

#include "engine/core/error.hpp"

namespace eta::ros1 {
namespace {

uint32_t RotateLeft(uint32_t x, int c) { return (x << c) | (x >> (32 - c)); }

std::string Trim(std::string_view s) {
  const auto begin = s.find_first_not_of(" \t\r\n");
  if (begin == std::string_view::npos) return "";
  const auto end = s.find_last_not_of(" \t\r\n");
  return std::string(s.substr(begin, end - begin + 1));
}

bool IsBuiltinType(std::string type) {
  static const std::set<std::string> kBuiltins = {
      "bool",   "byte",  "char",   "int8",    "uint8",   "int16",  "uint16", "int32",
      "uint32", "int64", "uint64", "float32", "float64", "string", "time",   "duration"};
  if (const auto bracket = type.find('['); bracket != std::string::npos) type.resize(bracket);
  return kBuiltins.count(type) > 0;
}

}  // namespace

std::string Md5Hex(std::string_view bytes) {
  static const std::array<uint32_t, 64> k = [] {
    std::array<uint32_t, 64> table{};
    // K[i] = floor(2^32 * |sin(i + 1)|), computed rather than typed.
    for (int i = 0; i < 64; ++i) {
      table[static_cast<size_t>(i)] =
          static_cast<uint32_t>(static_cast<uint64_t>(std::abs(std::sin(i + 1.0)) * 4294967296.0));
    }
    return table;
  }();
  static constexpr std::array<int, 64> shifts = {
      7,  12, 17, 22, 7,  12, 17, 22, 7,  12, 17, 22, 7,  12, 17, 22, 5,  9,  14, 20, 5,  9,
      14, 20, 5,  9,  14, 20, 5,  9,  14, 20, 4,  11, 16, 23, 4,  11, 16, 23, 4,  11, 16, 23,
      4,  11, 16, 23, 6,  10, 15, 21, 6,  10, 15, 21, 6,  10, 15, 21, 6,  10, 15, 21};
  std::vector<uint8_t> message(bytes.begin(), bytes.end());
  const uint64_t bit_length = static_cast<uint64_t>(bytes.size()) * 8;
  message.push_back(0x80);
  while (message.size() % 64 != 56) message.push_back(0);
  for (int i = 0; i < 8; ++i) message.push_back(static_cast<uint8_t>(bit_length >> (8 * i)));
  uint32_t a0 = 0x67452301, b0 = 0xefcdab89, c0 = 0x98badcfe, d0 = 0x10325476;
  for (size_t chunk = 0; chunk < message.size(); chunk += 64) {
    std::array<uint32_t, 16> m{};
    for (size_t i = 0; i < 16; ++i) {
      for (size_t b = 0; b < 4; ++b)
        m[i] |= static_cast<uint32_t>(message[chunk + 4 * i + b]) << (8 * b);
    }
    uint32_t a = a0, b = b0, c = c0, d = d0;
    for (int i = 0; i < 64; ++i) {
      uint32_t f;
      int g;
      if (i < 16) {
        f = (b & c) | (~b & d);
        g = i;
      } else if (i < 32) {
        f = (d & b) | (~d & c);
        g = (5 * i + 1) % 16;
      } else if (i < 48) {
        f = b ^ c ^ d;
        g = (3 * i + 5) % 16;
      } else {
        f = c ^ (b | ~d);
        g = (7 * i) % 16;
      }
      f = f + a + k[static_cast<size_t>(i)] + m[static_cast<size_t>(g)];
      a = d;
      d = c;
      c = b;
      b = b + RotateLeft(f, shifts[static_cast<size_t>(i)]);
    }
    a0 += a;
    b0 += b;
    c0 += c;
    d0 += d;
  }
  std::string hex;
  static constexpr char kDigits[] = "0123456789abcdef";
  for (uint32_t word : {a0, b0, c0, d0}) {
    for (int byte = 0; byte < 4; ++byte) {
      const uint8_t v = static_cast<uint8_t>(word >> (8 * byte));
      hex += kDigits[v >> 4];
      hex += kDigits[v & 15];
    }
  }
  return hex;
}

std::string RosMd5Text(std::string_view definition) {
  std::vector<std::string> constants, fields;
  std::istringstream lines{std::string(definition)};
  std::string raw;
  int line_number = 0;
  while (std::getline(lines, raw)) {
    ++line_number;
    const std::string where = "message definition line " + std::to_string(line_number);
    // A string constant keeps everything after '=' (comments included), as genmsg does.
    std::string line = Trim(raw);
    if (line.empty() || line[0] == '#') continue;
    std::istringstream words(line);
    std::string type, name;
    words >> type;
    std::string rest;
    std::getline(words, rest);
    rest = Trim(rest);
    const auto equals = rest.find('=');
    const auto hash = rest.find('#');
    if (equals != std::string::npos && (hash == std::string::npos || equals < hash)) {
      name = Trim(rest.substr(0, equals));
      std::string value = rest.substr(equals + 1);
      if (type != "string")
        value = Trim(value.substr(0, value.find('#')));
      else
        value = Trim(value);
      constants.push_back(type + " " + name + "=" + value);
      continue;
    }
    name = Trim(rest.substr(0, hash));
    if (name.empty() || name.find_first_of(" \t") != std::string::npos) {
      Fail(ErrorKind::kParse, where, "expected 'type name', got '" + line + "'");
    }
    if (!IsBuiltinType(type)) {
      Fail(ErrorKind::kUnsupported, where,
           "field type '" + type + "' is a nested message; only built-in types are supported");
    }
    fields.push_back(type + " " + name);
  }
  std::string text;
  for (const auto* group : {&constants, &fields}) {
    for (const auto& entry : *group) text += (text.empty() ? "" : "\n") + entry;
  }
  return text;
}

std::string RosMessageMd5(std::string_view definition) { return Md5Hex(RosMd5Text(definition)); }

}  // namespace eta::ros1
