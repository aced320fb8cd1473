// Applies one fault scenario (hil/sil/fault_scenario.hpp) to SIL mode 1 (hil/sil/can_loop.hpp) as a
// PeriodHook, and watches what the host and the controller do about it: when the fault was first
// detected (the kind's detection, docs/FAULTS.md), when the controller degraded or safe-stopped,
// and whether every torque command it produced was finite and within the joint limits.
//
//   frame faults   the host's FaultInjectingTransport on the bus (or all): receive faults for
//                  frames to the host, send faults for frames to the boards
//   board faults   the virtual joint board of the joint: silent, reset (once), OverCurrent
//                  (once), encoder offset / out-of-range value while the fault lasts
//   sensor faults  the strain board: a spike (once), silent; the inertial board silent
//   bus-off        the host's node on the bus; babbling: a BabblingNode on the bus's spare port
//   overrun        the host misses overrun_cycles periods (CanLoop::skip_host_periods), once
// Detection, per kind: the joint's SensorState invalid (board and encoder faults), any source of
// the bus invalid (bus-off, a babbling node: its joints, F/T or IMU), the F/T or the IMU
// invalid, the decoder's or the plausibility checks' counters rising (corrupt payload, wrong
// DLC), the skipped period (overrun); frame loss, late and duplicated frames only when the host
// latches a board of their buses silent (a gap beyond its allowance: a long delay's onset).
// Frame faults are added to the ports' fault sets and removed alone when the fault ends: other
// faults on the same ports (set by a test or another injector) go on.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "hil/sil/can_loop.hpp"
#include "hil/sil/fault_scenario.hpp"
#include "hil/sil/fault_transport.hpp"

namespace icub::hil {

struct FaultObservation {
  double start_s = -1.0;  // when the fault was switched on (absolute simulated time)
  double end_s = -1.0;    // off again (-1: lasted to the end)
  // The first period a frame was actually hit (random frame faults; the start for the others):
  // detection latencies run from here.
  double first_hit_s = -1.0;
  double detected_s = -1.0;
  double degraded_s = -1.0;                 // the first tick with Command::degraded set
  std::uint32_t degraded_bits = 0;          // every control::DegradedBit seen
  std::array<double, 256> degraded_at_s{};  // the first degraded ticks
  int degraded_count = 0;
  // Random corruption and wrong DLCs: every period in which the host's checks rejected frames
  // was one in which frames were hit (a rejection never lags the frame it rejects).
  bool detections_in_the_hit_period = true;
  double safe_stop_s = -1.0;        // the controller's safe stop
  bool torques_ok = true;           // every command finite and within model::torque_limit_Nm
  double worst_torque_ratio = 0.0;  // max |tau_j| / limit_j
  std::int64_t periods = 0;         // observed with the fault on or after it
};

class FaultInjector final : public PeriodHook {
 public:
  // start_s: the fault's start in absolute simulated time (the scenario's `when` resolved).
  FaultInjector(const FaultScenario& scenario, double start_s, double period_s);
  FaultInjector(const FaultInjector&) = delete;
  FaultInjector& operator=(const FaultInjector&) = delete;

  // Configure time: installs the hook on the loop (and a babbling node on its bus's spare port).
  // The loop must have been built with fault_ports for frame faults.
  void attach(CanLoop& loop);

  void before_period(CanLoop& loop, double t_s) noexcept override;
  void after_period(CanLoop& loop, double t_s) noexcept override;

  const FaultObservation& observation() const noexcept { return obs_; }
  const FaultScenario& scenario() const noexcept { return s_; }

 private:
  void switch_on(CanLoop& loop, double t_s) noexcept;
  void switch_off(CanLoop& loop, double t_s) noexcept;
  bool detected(CanLoop& loop) const noexcept;
  bool source_invalid_on(CanLoop& loop, int bus) const noexcept;
  bool board_silent(CanLoop& loop) const noexcept;
  std::uint64_t counter_sum(CanLoop& loop) const noexcept;
  std::uint64_t frames_hit(CanLoop& loop) const noexcept;
  hil::FrameFaults frame_faults() const noexcept;

  FaultScenario s_;
  double start_s_, end_s_, period_s_;
  bool on_ = false, done_ = false;
  std::uint64_t counters_at_start_ = 0;
  std::uint64_t last_counters_ = 0, last_hits_ = 0;
  int bus_ = -1;  // the bus the fault is on (-1: all)
  std::unique_ptr<hil::BabblingNode> babbler_;
  std::vector<int> rx_sets_, tx_sets_;  // per bus: the handles of this fault's sets (-1: none)
  FaultObservation obs_;
};

}  // namespace icub::hil
