// CSV column lists declared once, next to each row struct: a function template
//
//   template <class V> void visit_columns(V& v, const SomeRow& r) {
//     v.column("time_s", r.time_s);                 // one column
//     v.axes("com_", "xyz", "_m", r.com);           // com_x_m, com_y_m, com_z_m
//     v.named("fn_", kCorners, "_N", r.fn);         // fn_<name>_N for each name of a list
//     v.joints("tau_", "_Nm", r.tau_Nm);            // tau_<joint>_Nm, model::kJointNames' order
//   }
//
// drives both the header (CsvHeader below) and the rows (a writer visitor: CsvRow in
// hil/experiments/csv_row.hpp, or a record's own formatter), so that names and values cannot
// drift apart. An optional last argument of column() / axes() is a formatter the writer uses
// (void(std::ostream&, value)); the header ignores it.
#pragma once

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <iterator>
#include <ostream>
#include <string>

#include "model/model.hpp"

namespace icub::hil {

class CsvHeader {
 public:
  template <class T, class... F>
  void column(const char* name, const T&, F&&...) {
    add(name);
  }
  template <class Vec, class... F>
  void axes(const char* prefix, const char* axes, const char* unit, const Vec&, F&&...) {
    for (const char* a = axes; *a != '\0'; ++a) add(std::string(prefix) + *a + unit);
  }
  template <class Names, class Vec>
  void named(const char* prefix, const Names& names, const char* unit, const Vec&) {
    for (const char* n : names) add(std::string(prefix) + n + unit);
  }
  template <class Vec, class... F>
  void joints(const char* prefix, const char* unit, const Vec&, F&&...) {
    for (int j = 0; j < model::kNumJoints; ++j) {
      add(std::string(prefix) + model::kJointNames[j] + unit);
    }
  }
  const std::string& text() const noexcept { return text_; }

 private:
  void add(const std::string& name) {
    if (!text_.empty()) text_ += ',';
    text_ += name;
  }
  std::string text_;
};

// A row to a stream: each value through its column's formatter, or operator<< without one.
class CsvStreamWriter {
 public:
  explicit CsvStreamWriter(std::ostream& out) : out_(out) {}
  template <class T>
  void column(const char*, const T& x) {
    separate();
    out_ << x;
  }
  template <class T, class F>
  void column(const char*, const T& x, F&& format) {
    separate();
    format(out_, x);
  }
  template <class Vec>
  void axes(const char*, const char* axes, const char*, const Vec& v) {
    for (std::size_t i = 0; i < std::strlen(axes); ++i) column("", v[i]);
  }
  template <class Vec, class F>
  void axes(const char*, const char* axes, const char*, const Vec& v, F&& format) {
    for (std::size_t i = 0; i < std::strlen(axes); ++i) column("", v[i], format);
  }
  template <class Vec>
  void joints(const char*, const char*, const Vec& v) {
    for (int j = 0; j < model::kNumJoints; ++j) column("", v[static_cast<std::size_t>(j)]);
  }
  template <class Names, class Vec>
  void named(const char*, const Names& names, const char*, const Vec& v) {
    for (std::size_t i = 0; i < std::size(names); ++i) column("", v[i]);
  }

 private:
  void separate() {
    if (!first_) out_ << ',';
    first_ = false;
  }
  std::ostream& out_;
  bool first_ = true;
};

// A number with a fixed number of decimals ("%.6f": CsvFixed{6}).
struct CsvFixed {
  int digits;
  void operator()(std::ostream& o, double x) const {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*f", digits, x);
    o << buf;
  }
};
// A duration in ns printed as us with one decimal ("%.1f").
inline void csv_ns_as_us(std::ostream& o, std::int64_t ns) {
  CsvFixed{1}(o, 1e-3 * static_cast<double>(ns));
}

// The header line (without the newline) of a row struct with a visit_columns().
template <class Row>
std::string csv_header() {
  CsvHeader h;
  const Row row{};
  visit_columns(h, row);
  return h.text();
}

}  // namespace icub::hil
