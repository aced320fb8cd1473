#include "hil/runtime/telemetry_logger.hpp"

#include <cerrno>
#include <chrono>
#include <cstring>
#include <exception>
#include <pthread.h>
#include <sched.h>
#include <stdexcept>

namespace icub::hil::detail {
namespace {

constexpr std::size_t kBatch_records = 256;  // per ring and pass, so that neither starves
constexpr std::size_t kFileBuffer_bytes = 1 << 16;

void open_for_writing(std::ofstream& out, std::vector<char>& buffer, const std::string& path,
                      const char* what) {
  buffer.resize(kFileBuffer_bytes);
  out.rdbuf()->pubsetbuf(buffer.data(), static_cast<std::streamsize>(buffer.size()));
  errno = 0;
  out.open(path, std::ios::out | std::ios::trunc | std::ios::binary);
  if (!out.is_open()) {
    const int error = errno;
    throw std::runtime_error(std::string("telemetry: cannot open the ") + what + " '" + path +
                             "' for writing (" +
                             (error != 0 ? std::strerror(error) : "unknown error") +
                             "): check that its directory exists and is writable");
  }
}

}  // namespace

LoggerCore::LoggerCore(const TelemetryLoggerConfig& config, DrainStates drain_states)
    : config_(config),
      drain_states_(std::move(drain_states)),
      frames_(config.candump_path.empty() ? 2 : config.frame_ring_records) {
  for (const std::string& name : config.interfaces) {
    const bool bad =
        name.empty() || name.size() > 16 || name.find_first_of(" \t\n()#") != std::string::npos;
    if (bad) {
      throw std::invalid_argument("telemetry: interface name '" + name +
                                  "' cannot appear in a candump log: use 1 to 16 characters "
                                  "without blanks, '(', ')' or '#' (e.g. can0)");
    }
  }
  if (config.idle_sleep_ns <= 0) {
    throw std::invalid_argument(
        "telemetry: idle_sleep_ns = " + std::to_string(config.idle_sleep_ns) +
        " must be positive (1 ms = 1000000)");
  }
  if (!config.csv_path.empty()) {
    open_for_writing(csv_, csv_buffer_, config.csv_path, "state log");
    if (!config.csv_header.empty()) csv_ << config.csv_header << '\n';
  }
  if (!config.candump_path.empty()) {
    open_for_writing(candump_, candump_buffer_, config.candump_path, "bus log");
  }
}

LoggerCore::~LoggerCore() {
  if (thread_.joinable()) {
    stop_.store(true, std::memory_order_release);
    thread_.join();
  }
}

bool LoggerCore::log_frame(std::int64_t time_ns, int interface,
                           const firmware_if::CanFrame& frame) noexcept {
  return candump_.is_open() && frames_.try_push({time_ns, interface, frame});
}

void LoggerCore::start() {
  if (started_ || stopped_) {
    throw std::logic_error("telemetry: the logger was already started (or stopped): start() once");
  }
  started_ = true;
  thread_ = std::thread([this] {
    // Never compete with the loop: a thread started from a SCHED_FIFO one inherits its policy.
    sched_param normal{};
    ::pthread_setschedparam(::pthread_self(), SCHED_OTHER, &normal);
    run();
  });
}

void LoggerCore::check_stream(std::ofstream& out, const std::string& path) {
  if (out.is_open() && !out && stats_.error.empty()) {
    stats_.error = "telemetry: writing '" + path + "' failed: check the free space on its disk";
  }
}

bool LoggerCore::drain_once() {
  std::size_t n = 0;
  if (csv_.is_open()) n += drain_states_(csv_, kBatch_records);
  char line[96];
  CanLogRecord r;
  for (std::size_t k = 0; k < kBatch_records && frames_.try_pop(r); ++k, ++n) {
    if (r.interface < 0 || r.interface >= static_cast<int>(config_.interfaces.size())) {
      ++stats_.frames_unknown_interface;
      continue;
    }
    const int len = firmware_if::format_candump_line(
        r.frame, config_.interfaces[static_cast<std::size_t>(r.interface)].c_str(),
        config_.candump_offset_ns + r.time_ns, line);
    candump_.write(line, len);
    ++stats_.frames_written;
  }
  return n > 0;
}

void LoggerCore::run() noexcept {
  try {
    bool unflushed = false;
    while (true) {
      // Read before draining: what was pushed before stop() is then seen by this pass.
      const bool stopping = stop_.load(std::memory_order_acquire);
      if (drain_once()) {
        unflushed = true;
        continue;
      }
      if (stopping) break;
      if (unflushed) {  // idle: put what was written on disk (a crash then loses little)
        csv_.flush();
        candump_.flush();
        unflushed = false;
      }
      std::this_thread::sleep_for(std::chrono::nanoseconds(config_.idle_sleep_ns));
    }
  } catch (const std::exception& e) {
    stats_.error = std::string("telemetry: the logger thread stopped: ") + e.what();
  } catch (...) {
    stats_.error = "telemetry: the logger thread stopped on an unknown exception";
  }
}

TelemetryStats LoggerCore::stop() {
  if (!stopped_) {
    stopped_ = true;
    stop_.store(true, std::memory_order_release);
    if (thread_.joinable()) {
      thread_.join();
    } else {
      run();  // never started: drain here
    }
    for (auto* out : {&csv_, &candump_}) {
      if (out->is_open()) out->flush();
    }
    check_stream(csv_, config_.csv_path);
    check_stream(candump_, config_.candump_path);
    csv_.close();
    candump_.close();
  }
  TelemetryStats stats = stats_;
  stats.frames_dropped = frames_.dropped();
  return stats;
}

}  // namespace icub::hil::detail
