// The controller's link to a supervisor on the same machine: an operator's panel, a test rig, or
// the simulated plant of the two-process SIL. A tiny segment of POSIX shared memory
// ("/<name>", created by the supervisor) carries:
//
//   supervisor -> controller   a time grid to follow (its first period's CLOCK_MONOTONIC start,
//                              its period and its clock then), its clock at each period start,
//                              and requests: one-foot balance, stop, "the robot is supported"
//   controller -> supervisor   after every cycle: node state, phase, faults, step target and
//                              capture point (ControllerStatus); "done" once the runner returns
//
// Lock-free atomics, no system calls after set-up: real-time safe on both sides. SupervisorHook
// applies the requests and publishes the status around each period's cycle. The segment is a
// firmware_if/shm_segment.hpp one: the supervisor its owner, the controller its one slot, so a
// second supervisor or a second controller while the first lives is refused (naming its pid),
// and what a dead one left is taken over.
#pragma once

#include <cstdint>
#include <string>

#include "firmware_if/shm_segment.hpp"
#include "hil/runtime/controller_node.hpp"
#include "hil/runtime/realtime_runner.hpp"

namespace icub::hil {

// What the controller tells its supervisor after each cycle.
struct ControllerStatus {
  std::uint32_t node_state = 0;  // hil::NodeState
  std::uint32_t phase = 0;       // control::Phase
  std::uint32_t faults = 0;
  std::uint32_t step_clamped = 0;
  double step_target_xy[2] = {0.0, 0.0};
  double capture_point_xy[2] = {0.0, 0.0};
  std::int64_t cycles = 0;        // cycles run
  double controller_time_s = -1;  // the controller's clock at its last cycle (-1: none yet)
};

// The node's status after the cycle at now_s (cycles: the count to report).
ControllerStatus controller_status(const ControllerNode& node, std::int64_t cycles,
                                   double now_s) noexcept;

// Requests, as bits: set by the supervisor, never cleared.
inline constexpr std::uint32_t kRequestOneFoot = 1u << 0;    // request one-foot balance
inline constexpr std::uint32_t kRequestStop = 1u << 1;       // safe stop
inline constexpr std::uint32_t kRequestSupported = 1u << 2;  // the shut-down may idle the boards
// With kRequestOneFoot: stand on the right foot (without: the left).
inline constexpr std::uint32_t kRequestStanceRight = 1u << 3;

class SupervisorSegment {
 public:
  // create: the supervisor (replaces a segment whose supervisor has died; a live one's is
  // refused); else attach as the controller, waiting up to wait_s for a live supervisor to have
  // created it (a dead one's is not attached to). name: one word without '/'. Throws
  // std::runtime_error naming the segment.
  SupervisorSegment(const std::string& name, bool create, double wait_s = 10.0);
  ~SupervisorSegment();
  SupervisorSegment(const SupervisorSegment&) = delete;
  SupervisorSegment& operator=(const SupervisorSegment&) = delete;

  // The supervisor's grid: its first period's start (CLOCK_MONOTONIC), its clock then, its
  // period (wall time). The controller waits (up to wait_s) for it.
  void publish_grid(std::int64_t start_ns, double t0_s, std::int64_t period_ns) noexcept;
  [[nodiscard]] bool wait_grid(double wait_s, std::int64_t& start_ns, double& t0_s,
                               std::int64_t& period_ns) const noexcept;

  // The supervisor's clock at the start of its current period.
  void publish_time(double t_s) noexcept;
  double time() const noexcept;

  void request(std::uint32_t bits) noexcept;
  std::uint32_t requests() const noexcept;

  void publish_status(const ControllerStatus& s) noexcept;
  ControllerStatus status() const noexcept;
  void set_controller_done() noexcept;
  bool controller_done() const noexcept;

  const std::string& name() const noexcept { return name_; }
  // The supervisor: the pid of a dead supervisor whose segment it replaced (0: none).
  int reclaimed_from() const noexcept { return segment_.reclaimed_from(); }

 private:
  struct Block;
  static void read_status(const Block& b, ControllerStatus& s) noexcept;
  void attach(double wait_s);
  std::string name_;
  firmware_if::ShmSegment segment_;
  Block* block_ = nullptr;
};

// Around each period's cycle: the supervisor's requests applied once each (one-foot balance; the
// stop, with "supported" when asked), the status published after the cycle.
class SupervisorHook final : public RunnerHook {
 public:
  explicit SupervisorHook(SupervisorSegment& segment) noexcept : segment_(&segment) {}
  void before_cycle(ControllerNode& node, double now_s) noexcept override;
  void after_cycle(const ControllerNode& node, double now_s) noexcept override;

 private:
  SupervisorSegment* segment_;
  bool one_foot_sent_ = false, stop_sent_ = false;
  std::int64_t cycles_ = 0;
};

}  // namespace icub::hil
