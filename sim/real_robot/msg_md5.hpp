#pragma once
// ROS 1's message md5 sum (genmsg.compute_md5_text): the definition with comments and blank lines
// removed, constants first as "type name=value", then fields as "type name" (whitespace collapsed),
// joined by newlines, hashed with MD5. Only built-in field types are supported (nested message
// types would need their own sums substituted); others throw Error(kUnsupported).
#include <string>
#include <string_view>

namespace eta::ros1 {

std::string Md5Hex(std::string_view bytes);  // RFC 1321, lowercase hex
std::string RosMd5Text(std::string_view definition);
std::string RosMessageMd5(std::string_view definition);

}  // namespace eta::ros1
