// "Recovered", the one definition of a push recovered that every command judges by (push-recovery,
// push-sweep, balance, timing, the fault matrix, the two-process plant's verdict): the push was
// applied, the robot never fell, never entered the safe stop, its state stayed finite, and it was
// standing (sim/standing.hpp) at least settle_s (>= kMinSettle_s = 3 s) after the last touchdown
// or the last push's end, whichever is later. Pure, noexcept, no heap.
#pragma once

#include <cstdint>
#include <string>

namespace icub::hil {

// The shortest wait after the last touchdown (or the push) before standing is judged, s.
inline constexpr double kMinSettle_s = 3.0;

// What a run saw, up to its judgement (times in simulated s; < 0: never).
struct RecoveryEvidence {
  bool push_applied = false;       // a push applied
  double push_end_s = -1.0;        // the last applied push's end
  double last_touchdown_s = -1.0;  // < 0: no step landed
  // A step triggered and not landed, or a push under way or due (no judgement meanwhile).
  bool step_under_way = false;
  double fall_s = -1.0;
  double safe_stop_s = -1.0;
  double diverged_s = -1.0;
  double judged_at_s = -1.0;  // when standing was judged
  bool standing = false;      // the standing monitor then
};

// Why not recovered, bits.
enum RecoveryFailure : std::uint32_t {
  kRecoveryNoPush = 1u << 0,
  kRecoveryFell = 1u << 1,
  kRecoverySafeStop = 1u << 2,
  kRecoveryDiverged = 1u << 3,
  kRecoveryNotJudged = 1u << 4,  // not judged, or judged before settle_s had passed
  kRecoveryNotStanding = 1u << 5,
  kRecoveryPushMissed = 1u << 6,  // a push of the experiment never applied (hil::push_missed())
};

// When standing is to be judged: settle_s after the last touchdown or the push's end, whichever is
// later; < 0 while there is nothing to judge yet (no push, a step or push under way).
double recovery_judgement_s(const RecoveryEvidence& e, double settle_s) noexcept;

// The failures (0: recovered).
std::uint32_t recovery_failures(const RecoveryEvidence& e, double settle_s) noexcept;
inline bool recovered(const RecoveryEvidence& e, double settle_s) noexcept {
  return recovery_failures(e, settle_s) == 0;
}

// "fell, not standing" ("" for none).
std::string recovery_failure_names(std::uint32_t failures);

}  // namespace icub::hil
