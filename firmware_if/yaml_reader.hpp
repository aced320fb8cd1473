// YAML reading for the configure-time files (topologies, scenarios, experiments) with messages that
// name the file, the position, the field and what was expected:
//   "<file>:<line>:<col>: <field path>: found <what>, expected <what>".
// Configure-time only: allocates and throws std::runtime_error.
#pragma once

#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <initializer_list>
#include <stdexcept>
#include <string>
#include <utility>

#include <yaml-cpp/yaml.h>

#include "control/config_fields.hpp"
#include "model/spatial.hpp"

namespace icub::yaml {

// A double as text that reads back as the same double: %.15g when that round-trips (1000000,
// 0.1), else %.17g.
inline std::string format_number(double x) { return config::Range::format(x); }

// A double-quoted YAML string; control characters as \xNN escapes, so that any path reads back.
inline std::string quoted(const std::string& s) {
  std::string q = "\"";
  for (const char c : s) {
    const auto u = static_cast<unsigned char>(c);
    if (u < 0x20 || u == 0x7f) {
      static constexpr char kHex[] = "0123456789abcdef";
      q += "\\x";
      q += kHex[u >> 4];
      q += kHex[u & 0xf];
      continue;
    }
    if (c == '"' || c == '\\') q += '\\';
    q += c;
  }
  return q + '"';
}

// "a, b, c".
template <class Names>
std::string join(const Names& names) {
  std::string s;
  for (const auto& n : names) {
    if (!s.empty()) s += ", ";
    s += n;
  }
  return s;
}
inline std::string join(std::initializer_list<const char*> names) {
  return join<std::initializer_list<const char*>>(names);
}

// An integer as YAML 1.2 writes it: decimal digits with an optional sign, or 0x and hexadecimal
// digits. yaml-cpp's own conversion reads a leading 0 as octal ("010" eight, not ten) and "08" not
// at all. False for anything else or beyond long long.
inline bool decode_integer(const YAML::Node& node, long long& x) {
  if (!node.IsScalar()) return false;
  const std::string& s = node.Scalar();
  const bool hex = s.size() > 2 && s[0] == '0' && s[1] == 'x' &&
                   s.find_first_not_of("0123456789abcdefABCDEF", 2) == std::string::npos;
  const std::size_t first = !s.empty() && (s[0] == '-' || s[0] == '+') ? 1 : 0;
  const bool decimal =
      s.size() > first && s.find_first_not_of("0123456789", first) == std::string::npos;
  if (!hex && !decimal) return false;
  errno = 0;
  char* end = nullptr;
  x = std::strtoll(s.c_str() + (hex ? 2 : 0), &end, hex ? 16 : 10);
  return errno != ERANGE && end != nullptr && *end == '\0';
}

// Decimal digits only, within 64 bits.
inline bool decode_unsigned(const YAML::Node& node, std::uint64_t& x) {
  if (!node.IsScalar()) return false;
  const std::string& s = node.Scalar();
  if (s.empty() || s.find_first_not_of("0123456789") != std::string::npos) return false;
  errno = 0;
  x = std::strtoull(s.c_str(), nullptr, 10);
  return errno != ERANGE;
}

class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void fail(const YAML::Node& node, const std::string& path, const std::string& found,
                         const std::string& expected) const {
    std::string msg = file_;
    const YAML::Mark mark = node.Mark();
    if (mark.line >= 0)
      msg += ":" + std::to_string(mark.line + 1) + ":" + std::to_string(mark.column + 1);
    msg += ": " + path + ": found " + found + ", expected " + expected;
    throw std::runtime_error(msg);
  }

  // Short description of what a node holds, for "found ...".
  static std::string describe(const YAML::Node& node) {
    switch (node.Type()) {
      case YAML::NodeType::Null:
        return "nothing";
      case YAML::NodeType::Scalar:
        return "'" + node.Scalar() + "'";
      case YAML::NodeType::Sequence: {
        bool scalars = node.size() <= 8;
        for (const auto& item : node) scalars = scalars && item.IsScalar();
        if (!scalars) return "a list of " + std::to_string(node.size()) + " items";
        std::string s = "[";
        for (std::size_t i = 0; i < node.size(); ++i) s += (i ? ", " : "") + node[i].Scalar();
        return s + "]";
      }
      case YAML::NodeType::Map:
        return "a map";
      case YAML::NodeType::Undefined:
        break;
    }
    return "an undefined value";
  }

  // A map whose keys are all in `known`. A missing optional section is not an error: callers
  // only call this for present nodes.
  template <class Names>
  void check_map(const YAML::Node& node, const std::string& path, const Names& known) const {
    if (!node.IsMap()) {
      fail(node, path.empty() ? "(top level)" : path, describe(node),
           "a map with keys " + join(known));
    }
    for (const auto& kv : node) {
      const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : describe(kv.first);
      bool ok = false;
      for (const auto& k : known) ok = ok || key == k;
      if (!ok) {
        fail(kv.first, child(path, key), "unknown key '" + key + "'", "one of " + join(known));
      }
    }
  }
  void check_map(const YAML::Node& node, const std::string& path,
                 std::initializer_list<const char*> known) const {
    check_map<std::initializer_list<const char*>>(node, path, known);
  }

  static std::string child(const std::string& path, const std::string& key) {
    return path.empty() ? key : path + "." + key;
  }

  // Numbers are finite and inside a stated range, printed in their shortest round-trip form.
  double number(const YAML::Node& node, const std::string& path, double lo, double hi,
                const std::string& unit = "") const {
    return ranged(node, path, lo, hi, false, unit);
  }
  double positive(const YAML::Node& node, const std::string& path, double hi,
                  const std::string& unit = "") const {
    return ranged(node, path, 0.0, hi, true, unit);
  }
  double non_negative(const YAML::Node& node, const std::string& path, double hi,
                      const std::string& unit = "") const {
    return ranged(node, path, 0.0, hi, false, unit);
  }
  int integer_in(const YAML::Node& node, const std::string& path, long long lo,
                 long long hi) const {
    long long x = 0;
    if (!decode_integer(node, x) || x < lo || x > hi) {
      fail(node, path, describe(node),
           "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    }
    return static_cast<int>(x);
  }
  // Seeds: any 64-bit unsigned integer, never a negative one wrapped around.
  std::uint64_t unsigned_integer(const YAML::Node& node, const std::string& path) const {
    std::uint64_t x = 0;
    if (!decode_unsigned(node, x)) {
      fail(node, path, describe(node), "an integer in [0, 18446744073709551615]");
    }
    return x;
  }
  bool boolean(const YAML::Node& node, const std::string& path) const {
    bool b = false;
    if (!node.IsScalar() || !YAML::convert<bool>::decode(node, b)) {
      fail(node, path, describe(node), "true or false");
    }
    return b;
  }
  std::string text(const YAML::Node& node, const std::string& path) const {
    if (!node.IsScalar()) fail(node, path, describe(node), "a string");
    return node.Scalar();
  }
  // Each component within [-limit, limit].
  model::Vec3 vec3(const YAML::Node& node, const std::string& path, double limit) const {
    const char* expected = "a list of 3 numbers";
    if (!node.IsSequence() || node.size() != 3) fail(node, path, describe(node), expected);
    model::Vec3 v;
    for (int i = 0; i < 3; ++i) {
      v[i] = number(node[i], path + "[" + std::to_string(i) + "]", -limit, limit);
    }
    return v;
  }

 private:
  double ranged(const YAML::Node& node, const std::string& path, double lo, double hi, bool lo_open,
                const std::string& unit) const {
    double x = 0.0;
    const bool ok = node.IsScalar() && YAML::convert<double>::decode(node, x) && std::isfinite(x) &&
                    (lo_open ? x > lo : x >= lo) && x <= hi;
    if (!ok) {
      fail(node, path, describe(node),
           "a number in " + std::string(lo_open ? "(" : "[") + format_number(lo) + ", " +
               format_number(hi) + "]" + (unit.empty() ? "" : " " + unit));
    }
    return x;
  }

  std::string file_;
};

// The largest configuration file read: a larger one is not a configuration file.
inline constexpr std::size_t kMaxFileBytes = std::size_t{1} << 20;

// The whole file as text; `what` says what it should be ("scenario file (YAML, ...)"). Refused,
// naming the file: a missing or unreadable path; anything but a regular file (a directory, FIFO
// or device, opened without blocking); more than kMaxFileBytes; a NUL byte; a last line without
// its newline (a file cut short).
std::string read_text_file(const std::string& path, const char* what);

// The one YAML document of `text`, a map with at least one key. Refused with the source, line,
// column and field: a syntax error; an empty or comment-only text; a second document; a key twice
// in a map; a key that is not a plain name; anchors and aliases (not used in these files).
// `expected`: what the top level should be, for the message.
YAML::Node load_document(const std::string& text, const std::string& source,
                         const std::string& expected = "a map of sections");

// Calls read(value) when the map has the key.
template <typename F>
void optional(const YAML::Node& map, const char* key, F&& read) {
  const YAML::Node n = map[key];
  if (n.IsDefined()) read(n);
}

}  // namespace icub::yaml
