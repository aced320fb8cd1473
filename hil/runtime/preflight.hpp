// Pre-flight checks of the control PC before `icub-controller run` (docs/DEPLOYMENT.md): per bus of
// a topology, its SocketCAN interface exists, is CAN, is up with a carrier, has a transmit queue
// long enough for a 1 kHz cycle and runs at the topology's bitrate; and, for the host, a PREEMPT_RT
// kernel, the controller core isolated, its frequency governor and SMT. Every read of the system
// goes below PreflightOptions::root ("/" on the robot; a fake sysfs tree in tests); the bitrate
// comes from rtnetlink (firmware_if/can_netlink.hpp) through an injectable query. Board presence
// and firmware versions are not checked here: the robot interface's start-up sequence does that
// on the bus (firmware_if/robot_interface.hpp, RobotInterface::startup_step). Configure time
// only: allocates, never throws for a system state (a finding says what to do).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "firmware_if/can_netlink.hpp"
#include "firmware_if/topology.hpp"

namespace icub::hil {

enum class Severity : std::uint8_t { kOk, kInfo, kWarning, kError };
const char* severity_name(Severity s) noexcept;  // "ok", "info", "WARNING", "ERROR"

// One check's outcome. bus and interface are empty for host-wide checks.
struct Finding {
  Severity severity = Severity::kOk;
  std::string bus;
  std::string interface;
  std::string check;    // "exists", "type", "up", "txqueuelen", "bitrate", "can-state", ...
  std::string message;  // what was found and, unless ok, what to do
};

struct PreflightReport {
  std::vector<Finding> findings;
  int count(Severity s) const noexcept;
  bool ok() const noexcept { return count(Severity::kError) == 0; }
  void append(const PreflightReport& other);
};

using CanLinkQuery = std::function<firmware_if::CanLinkInfo(const std::string& interface)>;

struct PreflightOptions {
  std::string root = "/";    // sysfs is read at <root>/sys, procfs at <root>/proc
  int min_txqueuelen = 128;  // below: a warning (SocketCAN's default 10 overflows at 1 kHz)
  int controller_cpu = -1;   // >= 0: check_host checks this core; < 0: core checks skipped
  // The bit timing query; empty: the bitrate is not checked (an info finding says so).
  CanLinkQuery query_link = firmware_if::query_can_link;
};

// Per bus of `topology`: exists, type, up, txqueuelen, bitrate (and the controller's CAN state and
// listen-only mode when the kernel reports them).
[[nodiscard]] PreflightReport check_interfaces(const firmware_if::Topology& topology,
                                               const PreflightOptions& options);

// The host: PREEMPT_RT (<root>/sys/kernel/realtime), and for options.controller_cpu its isolation
// (isolcpus / nohz_full), its cpufreq governor, and SMT. Warnings only.
[[nodiscard]] PreflightReport check_host(const PreflightOptions& options);

// "0-2,5" -> {0, 1, 2, 5} (the kernel's CPU list format); malformed parts are skipped.
std::vector<int> parse_cpu_list(const std::string& text);

}  // namespace icub::hil
