// The configuration structs' YAML reader and writer, driven by their field lists
// (control/config_fields.hpp: one visit() per struct). Reading refuses unknown keys, duplicate
// keys, wrong types, non-finite numbers and values outside a field's rule, naming the file, the
// line and the field the way the file spells it:
//   "robot.yaml:12: controller.momentum.com_kp_1ps2: expected a finite number >= 0, got 'abc'"
// Keys a file leaves out keep the struct's values. Writing emits every field, numbers in their
// shortest round-trip form (std::to_chars), with its unit and rule as a comment.
// Configure time only: allocates and throws std::runtime_error.
#pragma once

#include <charconv>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <initializer_list>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "control/config_fields.hpp"
#include "firmware_if/yaml_reader.hpp"

namespace icub::yaml {

// "<file>:<line>: <path>: expected <what>, got <what>" (the line when the node has one).
[[noreturn]] inline void fail_field(const std::string& file, const YAML::Node& node,
                                    const std::string& path, const std::string& expected,
                                    const std::string& got) {
  std::string msg = file;
  if (node.IsDefined() && node.Mark().line >= 0) msg += ":" + std::to_string(node.Mark().line + 1);
  msg += ": " + (path.empty() ? std::string("(top level)") : path) + ": expected " + expected +
         ", got " + got;
  throw std::runtime_error(msg);
}

// The keys a struct's field list names, in order.
class KeyCollector {
 public:
  std::vector<std::string> keys;
  template <class... A>
  void number(const char* key, A&&...) {
    keys.emplace_back(key);
  }
  template <class... A>
  void integer(const char* key, A&&...) {
    keys.emplace_back(key);
  }
  template <class... A>
  void flag(const char* key, A&&...) {
    keys.emplace_back(key);
  }
  template <class E, class... A>
  void choice(const char* key, E&, std::initializer_list<config::Option<E>>, A&&...) {
    keys.emplace_back(key);
  }
  template <class... A>
  void numbers(const char* key, A&&...) {
    keys.emplace_back(key);
  }
  template <class... A>
  void text(const char* key, A&&...) {
    keys.emplace_back(key);
  }
  template <class S>
  void section(const char* key, S&) {
    keys.emplace_back(key);
  }
};

template <class S>
std::vector<std::string> field_keys(const S& s) {
  KeyCollector c;
  S copy = s;
  visit(c, copy);
  return c.keys;
}

// Reads the fields of one struct from a map node (see the file comment).
class FieldReader {
 public:
  FieldReader(std::string file, std::string path)
      : file_(std::move(file)), path_(std::move(path)) {}

  // node: the struct's map (a null node, `section:` with nothing under it, sets nothing).
  template <class S>
  void read(const YAML::Node& node, S& s) {
    if (node.IsNull()) return;
    const std::vector<std::string> known = field_keys(s);
    if (!node.IsMap()) {
      fail_field(file_, node, path_, "a map with keys " + join(known), Reader::describe(node));
    }
    std::set<std::string> seen;
    for (const auto& kv : node) {
      const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : Reader::describe(kv.first);
      bool ok = false;
      for (const std::string& k : known) ok = ok || k == key;
      if (!ok) {
        fail_field(file_, kv.first, child(key), "one of " + join(known),
                   "the unknown key '" + key + "'");
      }
      if (!seen.insert(key).second) {
        fail_field(file_, kv.first, child(key), "each key once", "a second '" + key + "'");
      }
    }
    node_.reset(node);
    visit(*this, s);
  }

  void number(const char* key, double& x, const char*, const config::Range& r) {
    const YAML::Node n = get(key);
    if (!n.IsDefined()) return;
    x = parse_number(n, child(key), r);
  }
  template <class T>
  void integer(const char* key, T& x, const char*, const config::IntRange& r) {
    const YAML::Node n = get(key);
    if (!n.IsDefined()) return;
    long long v = 0;
    if (!decode_integer(n, v) || !r.contains(v)) {
      fail_field(file_, n, child(key), r.describe(), Reader::describe(n));
    }
    x = static_cast<T>(v);
  }
  void flag(const char* key, bool& x, const char*) {
    const YAML::Node n = get(key);
    if (!n.IsDefined()) return;
    if (!n.IsScalar() || !YAML::convert<bool>::decode(n, x)) {
      fail_field(file_, n, child(key), "true or false", Reader::describe(n));
    }
  }
  template <class E>
  void choice(const char* key, E& x, std::initializer_list<config::Option<E>> options,
              const char*) {
    const YAML::Node n = get(key);
    if (!n.IsDefined()) return;
    if (n.IsScalar()) {
      for (const config::Option<E>& o : options) {
        if (n.Scalar() == o.name) {
          x = o.value;
          return;
        }
      }
    }
    fail_field(file_, n, child(key), config::describe_options(options), Reader::describe(n));
  }
  template <class Vec>
  void numbers(const char* key, Vec& x, const char*, const config::Range& r) {
    const YAML::Node n = get(key);
    if (!n.IsDefined()) return;
    const auto size = x.size();
    if (!n.IsSequence() || n.size() != static_cast<std::size_t>(size)) {
      fail_field(file_, n, child(key),
                 "a list of " + std::to_string(size) + " numbers, each " + r.describe(),
                 Reader::describe(n));
    }
    for (decltype(x.size()) i = 0; i < size; ++i) {
      x[i] = parse_number(n[static_cast<std::size_t>(i)],
                          child(key) + "[" + std::to_string(i) + "]", r);
    }
  }
  void text(const char* key, std::string& x, const char*) {
    const YAML::Node n = get(key);
    if (!n.IsDefined()) return;
    if (n.IsNull()) {
      x.clear();
      return;
    }
    if (!n.IsScalar()) fail_field(file_, n, child(key), "a string", Reader::describe(n));
    x = n.Scalar();
  }
  template <class S>
  void section(const char* key, S& s) {
    const YAML::Node n = get(key);
    if (!n.IsDefined()) return;
    FieldReader sub(file_, child(key));
    sub.read(n, s);
  }

 private:
  std::string child(const std::string& key) const {
    return path_.empty() ? key : path_ + "." + key;
  }
  // Through a const node: the non-const operator[] would add the key.
  YAML::Node get(const char* key) const { return static_cast<const YAML::Node&>(node_)[key]; }
  double parse_number(const YAML::Node& n, const std::string& path, const config::Range& r) const {
    double v = 0.0;
    if (!n.IsScalar() || !YAML::convert<double>::decode(n, v) || !r.contains(v)) {
      fail_field(file_, n, path, r.describe(), Reader::describe(n));
    }
    return v;
  }

  std::string file_;
  std::string path_;
  YAML::Node node_;
};

// Reads s from node (the map at `path` of `file`; see FieldReader).
template <class S>
void read_fields(const std::string& file, const YAML::Node& node, const std::string& path, S& s) {
  FieldReader r(file, path);
  r.read(node, s);
}

// Writes the fields of one struct as a YAML block, every field, at `indent` spaces.
class FieldWriter {
 public:
  FieldWriter(std::string& out, int indent) : out_(out), indent_(indent) {}

  void number(const char* key, const double& x, const char* unit, const config::Range& r) {
    line(key, format_number(x), std::string(unit) + "; " + r.describe());
  }
  template <class T>
  void integer(const char* key, const T& x, const char* unit, const config::IntRange& r) {
    line(key, std::to_string(x), std::string(unit) + "; " + r.describe());
  }
  void flag(const char* key, const bool& x, const char* meaning) {
    line(key, x ? "true" : "false", meaning);
  }
  template <class E>
  void choice(const char* key, const E& x, std::initializer_list<config::Option<E>> options,
              const char* meaning) {
    std::string name = "?";
    for (const config::Option<E>& o : options) {
      if (o.value == x) name = o.name;
    }
    line(key, name, std::string(meaning) + "; " + config::describe_options(options));
  }
  template <class Vec>
  void numbers(const char* key, const Vec& x, const char* unit, const config::Range& r) {
    std::string v = "[";
    for (decltype(x.size()) i = 0; i < x.size(); ++i) {
      v += (i > 0 ? ", " : "") + format_number(x[i]);
    }
    line(key, v + "]", std::string(unit) + "; each " + r.describe());
  }
  void text(const char* key, const std::string& x, const char* meaning) {
    line(key, quoted(x), meaning);
  }
  template <class S>
  void section(const char* key, S& s) {
    out_.append(static_cast<std::size_t>(indent_), ' ');
    out_ += key;
    out_ += ":\n";
    FieldWriter sub(out_, indent_ + 2);
    visit(sub, s);
  }

 private:
  void line(const char* key, const std::string& value, const std::string& comment) {
    out_.append(static_cast<std::size_t>(indent_), ' ');
    out_ += key;
    out_ += ": ";
    out_ += value;
    out_ += "  # ";
    out_ += comment;
    out_ += '\n';
  }
  std::string& out_;
  int indent_;
};

// `key:` and every field of s below it, at indent spaces.
template <class S>
void write_fields(std::string& out, const char* key, const S& s, int indent = 0) {
  FieldWriter w(out, indent);
  S copy = s;
  w.section(key, copy);
}

// The line (1-based) of the value at a dotted path in doc ("controller.step.max_late_s"), 0 when
// the file does not have it: for the constructors' cross-field messages.
inline int line_of(const YAML::Node& doc, const std::string& dotted) {
  YAML::Node n;
  if (!doc.IsDefined()) return 0;
  n.reset(doc);  // reset() rebinds; operator= would write into the document
  std::size_t start = 0;
  while (true) {
    if (!n.IsMap()) return 0;
    const std::size_t dot = dotted.find('.', start);
    const std::string key = dotted.substr(start, dot == std::string::npos ? dot : dot - start);
    const YAML::Node next = static_cast<const YAML::Node&>(n)[key];
    if (!next.IsDefined()) return 0;
    n.reset(next);
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  return n.Mark().line >= 0 ? n.Mark().line + 1 : 0;
}

}  // namespace icub::yaml
