// "Standing", the one definition every command and test judges by (simulation only: it reads
// the simulator's truth). The robot stands when, at this tick:
//   - its state is finite (not diverged);
//   - the fall detector finds nothing (sim/fall_detector.hpp): base height and tilt within its
//     limits, only the soles touching the ground;
//   - its feet carry it: both feet each at least min_foot_load_fraction of the weight (10%), or
//     one foot alone carrying at least that fraction with the other not touching at all (on one
//     foot); a foot that touches with less is neither loaded nor lifted;
// and, over the whole last speed_window_s (1 s, the tick's own sample included), the CoM's
// horizontal speed stayed below max_com_speed_mps (5 mm/s): the monitor has watched for the
// whole window and seen no faster sample in it.
//
// StandingMonitor is fed once per tick with the state after the simulator's step; fixed size,
// noexcept, no heap: copyable with the runner that owns it (the sweeps' snapshots).
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "model/data.hpp"
#include "sim/fall_detector.hpp"

namespace icub::sim {

class Simulator;

struct StandingConfig {
  FallThresholds fall;                  // base height, tilt, links touching
  double min_foot_load_fraction = 0.1;  // of the weight, per loaded foot
  double max_com_speed_mps = 0.005;     // CoM horizontal speed, strictly below
  double speed_window_s = 1.0;          // ... over the whole last this long
};

// Why the robot is not standing (StandingStatus::why_not), bits.
enum StandingWhyNot : std::uint32_t {
  kNotStandingDiverged = 1u << 0,  // a non-finite state
  kNotStandingBaseLow = 1u << 1,   // the fall detector's reasons
  kNotStandingBaseTilted = 1u << 2,
  kNotStandingLinkTouching = 1u << 3,
  kNotStandingFootUnloaded = 1u << 4,  // a foot touches with less than the fraction
  kNotStandingNoSupport = 1u << 5,     // no foot carries the fraction
  kNotStandingMoving = 1u << 6,        // a CoM speed at or above the limit within the window
  kNotStandingTooShort = 1u << 7,      // watched for less than the window
};

enum class StandingSupport : std::uint8_t { kNone, kTwoFeet, kLeftFoot, kRightFoot };
const char* standing_support_name(StandingSupport s) noexcept;  // "two feet", "the left foot"

// One tick's facts (what update() takes; built from the simulator by the other overload).
struct StandingSample {
  double time_s = 0.0;
  bool finite = true;
  FallStatus fall;
  std::array<double, 2> foot_load_N{};  // true normal force per foot (left, right), N
  std::array<bool, 2> foot_touching{};  // any corner of the foot in contact
  double weight_N = 1.0;                // m |g|
  double com_speed_mps = 0.0;           // CoM horizontal speed, true
};

struct StandingStatus {
  bool standing = false;
  std::uint32_t why_not = 0;  // StandingWhyNot bits; 0 when standing
  double time_s = -1.0;       // the last sample's time (< 0: none yet)
  StandingSupport support = StandingSupport::kNone;
  std::array<double, 2> foot_load_fraction{};  // left, right: normal force / weight
  double com_speed_mps = 0.0;                  // now
  double window_max_speed_mps = 0.0;           // the largest over the window (the last second)
  double last_fast_s = -1.0;                   // the last sample at or above the limit (< 0: none)
  double watched_s = 0.0;                      // time since the first sample
  double standing_since_s = -1.0;              // standing without a break since (< 0: not)
  FallStatus fall;
};

class StandingMonitor {
 public:
  explicit StandingMonitor(const StandingConfig& config = {}) noexcept;

  // Forgets the history (the speed window starts again).
  void reset() noexcept;
  // The state after the simulator's step: data holds its placements, velocities and CoM
  // (model::forward_kinematics with v, model::centroidal_bias, as hil/sil/sim_truth.hpp does).
  const StandingStatus& update(const Simulator& sim, const model::Data& data) noexcept;
  const StandingStatus& update(const StandingSample& sample) noexcept;

  const StandingStatus& status() const noexcept { return status_; }
  const StandingConfig& config() const noexcept { return config_; }

 private:
  // The window's speed maxima: (time, speed) decreasing in speed, oldest first (a ring). More
  // samples than kCapacity in one window (a period under 0.25 ms) drop the oldest maxima: the
  // reported maximum may then be low; standing itself uses last_fast_s, which is exact.
  static constexpr int kCapacity = 4096;
  struct Peak {
    double t_s, speed_mps;
  };
  void push_speed(double t_s, double speed_mps) noexcept;

  StandingConfig config_;
  StandingStatus status_;
  double first_s_ = -1.0;
  std::array<Peak, kCapacity> peaks_{};
  int head_ = 0, size_ = 0;
};

// The sample of the simulator's current state (the fall detector with config's thresholds).
StandingSample standing_sample(const Simulator& sim, const model::Data& data,
                               const FallThresholds& fall) noexcept;

// "standing on two feet (left 51%, right 49% of the weight; CoM 1.2 mm/s, at most 3.4 mm/s over
// the last 1 s)" or "not standing: CoM moving (6.1 mm/s at 9.120 s; limit 5 mm/s over the last
// 1 s), ..." (report time: allocates).
std::string describe_standing(const StandingStatus& s, const StandingConfig& c = {});
// The why_not bits in words, comma separated ("" for none).
std::string standing_why_not_names(std::uint32_t why_not);

}  // namespace icub::sim
