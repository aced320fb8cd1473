// One CSV row of numbers, printed with std::to_chars (locale-independent, the same bits give the
// same text) to a fixed number of significant digits. Reserves its buffer up front so that
// filling a row does not allocate. Also the writer visitor of the row structs' column lists
// (hil/runtime/csv_columns.hpp): visit_columns(row, record) appends the record's values.
#pragma once

#include <charconv>
#include <cstring>
#include <iterator>
#include <string>

#include <Eigen/Core>

#include "hil/runtime/csv_columns.hpp"
#include "model/model.hpp"

namespace icub::hil {

class CsvRow {
 public:
  explicit CsvRow(int precision) : precision_(precision) { text_.reserve(8192); }
  void clear() { text_.clear(); }
  void add(double x) {
    char buf[40];
    const auto res =
        std::to_chars(buf, buf + sizeof buf, x, std::chars_format::general, precision_);
    if (!text_.empty()) text_ += ',';
    text_.append(buf, res.ptr);
  }
  void add(const model::Vec3& v) {
    for (int i = 0; i < 3; ++i) add(v[i]);
  }
  // Every coefficient of a vector, in order.
  template <typename V>
  void add_all(const V& v) {
    for (Eigen::Index i = 0; i < v.size(); ++i) add(v[i]);
  }
  const std::string& text() const { return text_; }

  // The column-list visitor (hil/runtime/csv_columns.hpp).
  void column(const char*, double x) { add(x); }
  template <typename V>
  void axes(const char*, const char* axes, const char*, const V& v) {
    for (Eigen::Index i = 0; i < static_cast<Eigen::Index>(std::strlen(axes)); ++i) add(v[i]);
  }
  template <typename V>
  void joints(const char*, const char*, const V& v) {
    add_all(v);
  }
  template <typename Names, typename V>
  void named(const char*, const Names& names, const char*, const V& v) {
    for (std::size_t i = 0; i < std::size(names); ++i) add(v[static_cast<Eigen::Index>(i)]);
  }

 private:
  int precision_;
  std::string text_;
};

}  // namespace icub::hil
