// The one piece of JSON writing the reports share (bus load, timing, fault matrix): a string
// value, quoted, with quotes and backslashes escaped. The reports write their numbers directly.
#pragma once

#include <string>

namespace icub::hil {

inline std::string json_string(const std::string& s) {
  std::string o = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    o += c;
  }
  return o + "\"";
}

}  // namespace icub::hil
