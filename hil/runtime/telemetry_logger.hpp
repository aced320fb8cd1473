// The logger thread: drains two SpscRings filled by the control loop, state records into a CSV
// file (one row per record, formatted by the caller's function in the logger thread) and CAN
// frames into a `candump -l` file (firmware_if/candump_log.hpp), so that the loop itself never
// formats, writes or waits. The thread is not real-time: it polls, sleeps idle_sleep_ns when both
// rings are empty, and lowers itself to SCHED_OTHER in case it was started from a SCHED_FIFO
// thread (start it before apply_realtime so that it does not inherit the loop's CPU either).
//
//   TelemetryLogger<Row> log(config, [](std::ostream& o, const Row& r) { o << r.t << ',' << r.q;
//   }); log.start(); each tick:  log.log_state(row); log.log_frame(t_ns, 0, frame);   // noexcept,
//   no heap log.stop();  // drains what is left, flushes, joins: the counts of written and dropped
//
// Configure time (the constructor) opens the files, throwing std::runtime_error naming the file,
// and allocates the rings. Nothing is lost unless a ring overflowed (counted as dropped) or a
// write failed (TelemetryStats::error), provided the producer's last push happens before stop()
// (same thread, or joined).
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <fstream>
#include <functional>
#include <iosfwd>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "firmware_if/can_frame.hpp"
#include "firmware_if/candump_log.hpp"
#include "hil/runtime/telemetry_ring.hpp"

namespace icub::hil {

// One frame seen on a bus; interface indexes TelemetryLoggerConfig::interfaces.
struct CanLogRecord {
  std::int64_t time_ns = 0;
  int interface = 0;
  firmware_if::CanFrame frame;
};

struct TelemetryLoggerConfig {
  std::string csv_path;                   // the state log; empty: none (log_state refuses)
  std::string csv_header;                 // its first line, without the newline; empty: none
  std::size_t state_ring_records = 4096;  // power of two
  std::string candump_path;               // the bus log; empty: none (log_frame refuses)
  std::vector<std::string> interfaces;    // names in the bus log ("can0", ...), up to 16 characters
  std::size_t frame_ring_records = 16384;  // power of two
  // Added to CanLogRecord::time_ns in the bus log: the fixed epoch of lockstep runs by default;
  // real-time runs pass CLOCK_REALTIME - CLOCK_MONOTONIC for wall-clock stamps.
  std::int64_t candump_offset_ns = firmware_if::kSilLogEpoch_s * 1'000'000'000;
  std::int64_t idle_sleep_ns = 1'000'000;
};

struct TelemetryStats {
  std::uint64_t states_written = 0;
  std::uint64_t states_dropped = 0;  // the state ring was full
  std::uint64_t frames_written = 0;
  std::uint64_t frames_dropped = 0;            // the frame ring was full
  std::uint64_t frames_unknown_interface = 0;  // not written: no such entry in interfaces
  std::string error;  // the first write or format error, naming the file; empty if none
};

namespace detail {

// The part that does not depend on the state record's type (hil/runtime/telemetry_logger.cpp).
class LoggerCore {
 public:
  // Drains up to max_records state records into the stream (the CSV), returns how many.
  using DrainStates = std::function<std::size_t(std::ostream& csv, std::size_t max_records)>;

  LoggerCore(const TelemetryLoggerConfig& config, DrainStates drain_states);
  ~LoggerCore();
  LoggerCore(const LoggerCore&) = delete;
  LoggerCore& operator=(const LoggerCore&) = delete;

  [[nodiscard]] bool log_frame(std::int64_t time_ns, int interface,
                               const firmware_if::CanFrame& frame) noexcept;
  bool has_csv() const noexcept { return csv_.is_open(); }
  void start();
  // The frame counts and the error; the state counts are the caller's.
  TelemetryStats stop();
  std::uint64_t frames_dropped() const noexcept { return frames_.dropped(); }

 private:
  void run() noexcept;
  bool drain_once();  // true when something was written
  void check_stream(std::ofstream& out, const std::string& path);

  TelemetryLoggerConfig config_;
  DrainStates drain_states_;
  SpscRing<CanLogRecord> frames_;
  std::vector<char> csv_buffer_, candump_buffer_;
  std::ofstream csv_, candump_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  bool started_ = false, stopped_ = false;
  TelemetryStats stats_;  // the frame counts and error: the logger thread's until joined
};

}  // namespace detail

template <class StateRecord>
class TelemetryLogger {
 public:
  // Writes one record's fields (no newline: the logger ends the row). Runs in the logger thread.
  using Formatter = std::function<void(std::ostream&, const StateRecord&)>;

  TelemetryLogger(const TelemetryLoggerConfig& config, Formatter format)
      : states_(config.csv_path.empty() ? 2 : config.state_ring_records),
        format_(std::move(format)),
        core_(config, [this](std::ostream& csv, std::size_t max_records) {
          return drain(csv, max_records);
        }) {}
  TelemetryLogger(const TelemetryLogger&) = delete;
  TelemetryLogger& operator=(const TelemetryLogger&) = delete;

  // The loop's side: noexcept, no heap, never blocks. False when the ring is full (counted) or
  // there is no such log.
  [[nodiscard]] bool log_state(const StateRecord& record) noexcept {
    return core_.has_csv() && states_.try_push(record);
  }
  [[nodiscard]] bool log_frame(std::int64_t time_ns, int interface,
                               const firmware_if::CanFrame& frame) noexcept {
    return core_.log_frame(time_ns, interface, frame);
  }

  // Starts the thread (once). Without it, stop() drains in the calling thread.
  void start() { core_.start(); }
  // Drains what is left, flushes, closes the files and joins. Later calls return the same.
  TelemetryStats stop() {
    TelemetryStats stats = core_.stop();  // joins: states_written_ is final after it
    stats.states_written = states_written_;
    stats.states_dropped = states_.dropped();
    return stats;
  }

  std::uint64_t states_dropped() const noexcept { return states_.dropped(); }
  std::uint64_t frames_dropped() const noexcept { return core_.frames_dropped(); }

 private:
  std::size_t drain(std::ostream& csv, std::size_t max_records) {
    std::size_t n = 0;
    StateRecord record;
    while (n < max_records && states_.try_pop(record)) {
      format_(csv, record);
      csv.put('\n');
      ++n;
    }
    states_written_ += n;
    return n;
  }

  SpscRing<StateRecord> states_;
  Formatter format_;
  std::uint64_t states_written_ = 0;  // the logger thread's until joined
  detail::LoggerCore core_;           // last: its thread uses the members above and is joined first
};

}  // namespace icub::hil
