#include "hil/experiments/recovery.hpp"

namespace icub::hil {
namespace {

constexpr double kTolerance_s = 1e-6;  // the judgement's tick against its due time

}  // namespace

double recovery_judgement_s(const RecoveryEvidence& e, double settle_s) noexcept {
  if (!e.push_applied || e.step_under_way) return -1.0;
  const double from = e.last_touchdown_s > e.push_end_s ? e.last_touchdown_s : e.push_end_s;
  return from < 0.0 ? -1.0 : from + settle_s;
}

std::uint32_t recovery_failures(const RecoveryEvidence& e, double settle_s) noexcept {
  std::uint32_t f = 0;
  if (!e.push_applied) f |= kRecoveryNoPush;
  if (e.fall_s >= 0.0) f |= kRecoveryFell;
  if (e.safe_stop_s >= 0.0) f |= kRecoverySafeStop;
  if (e.diverged_s >= 0.0) f |= kRecoveryDiverged;
  const double due = recovery_judgement_s(e, settle_s);
  if (due < 0.0 || e.judged_at_s < 0.0 || e.judged_at_s + kTolerance_s < due) {
    f |= kRecoveryNotJudged;
  } else if (!e.standing) {
    f |= kRecoveryNotStanding;
  }
  return f;
}

std::string recovery_failure_names(std::uint32_t failures) {
  static constexpr const char* kNames[] = {"no push",           "fell",           "safe stop",
                                           "diverged",          "not judged yet", "not standing",
                                           "a push not applied"};
  std::string out;
  for (int b = 0; b < 7; ++b) {
    if ((failures & (1u << b)) == 0) continue;
    if (!out.empty()) out += ", ";
    out += kNames[b];
  }
  return out;
}

}  // namespace icub::hil
