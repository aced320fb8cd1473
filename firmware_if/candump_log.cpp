#include "firmware_if/candump_log.hpp"

#include <memory>
#include <ostream>

namespace icub::firmware_if {
namespace {

constexpr char kHex[] = "0123456789ABCDEF";

}  // namespace

int format_candump_line(const CanFrame& f, const char* interface, std::int64_t time_ns,
                        std::span<char> out) noexcept {
  // Fields: "(" 10+ digits "." 6 digits ") " interface " " 3 hex "#" 16 hex "\n".
  char buf[96];
  std::size_t n = 0;
  auto put = [&](char c) {
    if (n < sizeof buf) buf[n++] = c;
  };
  const std::int64_t us_total = time_ns / 1000;
  std::int64_t s = us_total / 1000000;
  const std::int64_t us = us_total % 1000000;
  char digits[20];
  int nd = 0;
  do {
    digits[nd++] = static_cast<char>('0' + s % 10);
    s /= 10;
  } while (s > 0 && nd < 20);
  put('(');
  while (nd > 0) put(digits[--nd]);
  put('.');
  for (std::int64_t div = 100000; div > 0; div /= 10) put(static_cast<char>('0' + (us / div) % 10));
  put(')');
  put(' ');
  for (const char* p = interface; *p != '\0' && n < 40; ++p) put(*p);
  put(' ');
  put(kHex[(f.id >> 8) & 0x7]);
  put(kHex[(f.id >> 4) & 0xF]);
  put(kHex[f.id & 0xF]);
  put('#');
  for (int k = 0; k < f.dlc && k < kMaxDataBytes; ++k) {
    put(kHex[f.data[static_cast<std::size_t>(k)] >> 4]);
    put(kHex[f.data[static_cast<std::size_t>(k)] & 0xF]);
  }
  put('\n');
  if (n > out.size()) return 0;
  for (std::size_t i = 0; i < n; ++i) out[i] = buf[i];
  return static_cast<int>(n);
}

CandumpRecorder::CandumpRecorder(std::size_t capacity, std::int64_t epoch_s)
    : records_(capacity == 0 ? 1 : capacity), epoch_s_(epoch_s) {}

BusObserver& CandumpRecorder::observer(const std::string& interface) {
  interfaces_.push_back(interface);
  taps_.push_back(std::make_unique<Tap>(this, static_cast<int>(interfaces_.size()) - 1));
  return *taps_.back();
}

void CandumpRecorder::record(const CanFrame& frame, int interface_index,
                             std::int64_t time_ns) noexcept {
  if (size_ == records_.size()) {
    head_ = (head_ + 1) % records_.size();  // overwrite the oldest
    --size_;
    ++overwritten_;
  }
  records_[(head_ + size_) % records_.size()] = {frame, interface_index, time_ns};
  ++size_;
}

void CandumpRecorder::write(std::ostream& out) {
  char line[96];
  for (std::size_t k = 0; k < size_; ++k) {
    const Record& r = records_[(head_ + k) % records_.size()];
    const int n =
        format_candump_line(r.frame, interfaces_[static_cast<std::size_t>(r.interface)].c_str(),
                            epoch_s_ * 1000000000 + r.time_ns, line);
    out.write(line, n);
  }
  head_ = size_ = 0;
}

}  // namespace icub::firmware_if
