// Field lists of the configuration structs, declared once next to each struct (the way moteus
// serialises its configurations): a function template
//
//   template <class V> void visit(V& v, SomeConfig& c) {
//     v.number("period_s", c.period_s, "s, the tick period", config::open_closed(0.0, 1.0));
//     v.section("trigger", c.trigger);   // a nested struct: v calls visit(v, c.trigger)
//   }
//
// in the struct's own namespace (found by argument-dependent lookup) names each field once with
// its unit or meaning and its rule. Visitors read files (firmware_if/config_yaml.hpp), write them,
// and check the rules (check_fields below, which the constructors call). Rules that relate two
// fields (x_min < x_max) stay in the constructors, whose messages name the fields as files do.
//
// A visitor V provides:
//   number(key, double&, unit, Range)            a finite number within the range
//   integer(key, T&, unit, IntRange)             an integer type T within the range
//   flag(key, bool&, meaning)
//   choice(key, E&, {Option<E>...}, meaning)     an enum spelled by name
//   numbers(key, vector&, unit, Range)           a fixed-size vector (size(), operator[])
//   text(key, std::string&, meaning)
//   section(key, S&)                             a nested struct with its own visit()
//
// Standard library only: control/ stays free of I/O; configure time only (strings, throws).
#pragma once

#include <charconv>
#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <limits>
#include <stdexcept>
#include <string>
#include <string_view>

namespace icub::config {

// The bounds of a number; every number must also be finite.
struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false, hi_open = false;

  bool contains(double x) const noexcept {
    if (!std::isfinite(x)) return false;
    if (lo_open ? !(x > lo) : !(x >= lo)) return false;
    return hi_open ? x < hi : x <= hi;
  }
  // "a finite number > 0", "a finite number in [0, 600]".
  std::string describe() const {
    const bool has_lo = std::isfinite(lo), has_hi = std::isfinite(hi);
    std::string s = "a finite number";
    if (has_lo && has_hi) {
      s += std::string(" in ") + (lo_open ? "(" : "[") + format(lo) + ", " + format(hi) +
           (hi_open ? ")" : "]");
    } else if (has_lo) {
      s += std::string(lo_open ? " > " : " >= ") + format(lo);
    } else if (has_hi) {
      s += std::string(hi_open ? " < " : " <= ") + format(hi);
    }
    return s;
  }
  // Text that reads back as the same double: %.15g when that round-trips, else %.17g.
  static std::string format(double x) {
    char buf[32];
    auto end = std::to_chars(buf, buf + sizeof buf, x, std::chars_format::general, 15).ptr;
    double back = 0.0;
    std::from_chars(buf, end, back);
    if (back != x)
      end = std::to_chars(buf, buf + sizeof buf, x, std::chars_format::general, 17).ptr;
    return std::string(buf, end);
  }
};

inline constexpr double kInf = std::numeric_limits<double>::infinity();
inline constexpr Range finite() { return {}; }
inline constexpr Range positive() { return {0.0, kInf, true, false}; }
inline constexpr Range non_negative() { return {0.0, kInf, false, false}; }
inline constexpr Range negative() { return {-kInf, 0.0, false, true}; }
inline constexpr Range closed(double lo, double hi) { return {lo, hi, false, false}; }
inline constexpr Range open(double lo, double hi) { return {lo, hi, true, true}; }
inline constexpr Range closed_open(double lo, double hi) { return {lo, hi, false, true}; }
inline constexpr Range open_closed(double lo, double hi) { return {lo, hi, true, false}; }

// The bounds of an integer.
struct IntRange {
  long long lo = 0;
  long long hi = 1'000'000'000LL;
  bool contains(long long x) const noexcept { return x >= lo && x <= hi; }
  std::string describe() const {
    return "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  }
};
inline constexpr IntRange at_least(long long lo, long long hi = 1'000'000'000LL) {
  return {lo, hi};
}

// One spelling of an enum value.
template <class E>
struct Option {
  const char* name;
  E value;
};

// "a, b or c".
template <class E>
std::string describe_options(std::initializer_list<Option<E>> options) {
  std::string s;
  std::size_t i = 0;
  for (const Option<E>& o : options) {
    if (i > 0) s += i + 1 == options.size() ? " or " : ", ";
    s += o.name;
    ++i;
  }
  return s;
}

// The one configure-time check: throws std::invalid_argument "field: expected ...", the field
// spelled as in the files ("controller.step.swing.step_time_s").
inline void require(bool ok, std::string_view field, std::string_view expected) {
  if (!ok) {
    throw std::invalid_argument(std::string(field) + ": expected " + std::string(expected));
  }
}

// Checks every field's rule; the first field out of its rule throws std::invalid_argument
// "<prefix>.<path>: expected <rule>, got <value>".
class FieldChecker {
 public:
  explicit FieldChecker(std::string prefix) : path_(std::move(prefix)) {}

  void number(const char* key, const double& x, const char*, const Range& r) const {
    if (!r.contains(x)) fail(key, r.describe(), Range::format(x));
  }
  template <class T>
  void integer(const char* key, const T& x, const char*, const IntRange& r) const {
    const long double v = static_cast<long double>(x);
    if (!(v >= static_cast<long double>(r.lo) && v <= static_cast<long double>(r.hi))) {
      fail(key, r.describe(), std::to_string(x));
    }
  }
  void flag(const char*, const bool&, const char*) const {}
  template <class E>
  void choice(const char* key, const E& x, std::initializer_list<Option<E>> options,
              const char*) const {
    for (const Option<E>& o : options) {
      if (o.value == x) return;
    }
    fail(key, describe_options(options), std::to_string(static_cast<long long>(x)));
  }
  template <class Vec>
  void numbers(const char* key, const Vec& x, const char*, const Range& r) const {
    for (decltype(x.size()) i = 0; i < x.size(); ++i) {
      if (!r.contains(x[i])) {
        fail((std::string(key) + "[" + std::to_string(i) + "]").c_str(), r.describe(),
             Range::format(x[i]));
      }
    }
  }
  void text(const char*, const std::string&, const char*) const {}
  template <class S>
  void section(const char* key, S& s) {
    const std::string saved = path_;
    path_ = child(key);
    visit(*this, s);
    path_ = saved;
  }

 private:
  std::string child(const char* key) const { return path_.empty() ? key : path_ + "." + key; }
  [[noreturn]] void fail(const char* key, const std::string& expected,
                         const std::string& got) const {
    throw std::invalid_argument(child(key) + ": expected " + expected + ", got " + got);
  }
  std::string path_;
};

// The rules of every field of config (a struct with a visit()), named under prefix.
template <class S>
void check_fields(const std::string& prefix, const S& config) {
  FieldChecker checker(prefix);
  S copy = config;  // visit() takes the fields by reference for the readers
  visit(checker, copy);
}

}  // namespace icub::config
