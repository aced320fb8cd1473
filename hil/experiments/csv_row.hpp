// One CSV row of numbers, printed with std::to_chars (locale-independent, the same bits give the
// same text) to a fixed number of significant digits. Reserves its buffer up front so that
// filling a row does not allocate.
#pragma once

#include <charconv>
#include <string>

#include <Eigen/Core>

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

 private:
  int precision_;
  std::string text_;
};

}  // namespace icub::hil
