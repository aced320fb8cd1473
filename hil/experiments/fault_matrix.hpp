// The fault matrix (docs/FAULTS.md): each fault scenario (hil/experiments/faults/*.yaml) applied to
// the paper's push experiment in SIL mode 1 (lockstep over CAN), and judged: each fault detected
// within its bound (when it has one), the reaction as documented (ride through, degrade, safe
// stop; a safe stop within the controller's ride-through allowance after the detection), no
// non-finite or over-limit torque ever commanded, the push recovered (hil/experiments/
// recovery.hpp) where the scenario says it must, and the outcome: the run goes on until
// expect.judge_after_s (5 s) past the latest of the faults' onsets, the safe stop and the push's
// end, and is judged then: standing (sim/standing.hpp), fell (and when), or not capturable (the
// true ICP outside every support the controller could still reach, hil/experiments/
// capturability.hpp, with the bound). A row passes its outcome when it expected standing and
// stands, expected crane (a fall is expected), or expected not_capturable and either stands or
// is found not capturable.
//
//   icub-sil faults [SCENARIO.yaml ...] [--experiment FILE] [--json FILE] [--quiet]
//
// prints the matrix (fault, bound, measured latency, reaction expected and seen, the push, the
// outcome expected and seen, its time, the judgement's time, pass); exit 0 when every row passes,
// 1 when one fails, 2 for bad files or options.
#pragma once

#include <iosfwd>
#include <string>
#include <vector>

#include "hil/experiments/capturability.hpp"
#include "hil/experiments/push_experiment.hpp"
#include "hil/sil/fault_injector.hpp"
#include "hil/sil/fault_scenario.hpp"
#include "sim/standing.hpp"

namespace icub::hil {

// What the row ended in (FaultMatrixRow::outcome).
// kDiverged: the simulation left physics (sim::Divergence); never an expected outcome.
enum class SeenOutcome : std::uint8_t { kStanding, kNotCapturable, kFell, kNotStanding, kDiverged };
const char* seen_outcome_name(SeenOutcome o) noexcept;  // "standing", "not_capturable", ...

struct FaultMatrixRow {
  FaultScenario scenario;
  FaultObservation observed;                   // the first fault's (observed_all[0])
  std::vector<FaultObservation> observed_all;  // one per fault (fault_count(scenario))
  std::vector<double> latency_all_s;           // detected - first hit per fault (-1: not)
  PushResult push;
  bool push_recovered = false;  // recovered (hil/experiments/recovery.hpp) at judged_at_s
  std::uint32_t push_recovery_failures = 0;              // RecoveryFailure bits then
  FaultReaction reaction = FaultReaction::kRideThrough;  // what happened
  double latency_s = -1.0;                               // the first fault's
  // The outcome, judged at judged_at_s (the run's last tick).
  SeenOutcome outcome = SeenOutcome::kNotStanding;
  double outcome_s = -1.0;  // standing since, the fall, or the judgement (not standing)
  double judged_at_s = -1.0;
  sim::StandingStatus standing;  // then
  CaptureBound capture;          // at the safe stop, or at the latest onset
  bool detected_ok = false, reaction_ok = false, torques_ok = false, recovery_ok = false,
       outcome_ok = false;
  bool pass() const noexcept {
    return detected_ok && reaction_ok && torques_ok && recovery_ok && outcome_ok;
  }
  std::string why;  // the failed checks, in words
};

// The fault-free run's events (the clocks push, trigger and touchdown of fault_scenario.hpp).
struct FaultAnchors {
  double push_s = -1.0, trigger_s = -1.0, touchdown_s = -1.0;
};
// When the experiment's push starts (the set-up without faults is deterministic), s.
double push_start_s(const PushExperiment& e);
// The whole fault-free run over CAN (throws when its set-up fails).
FaultAnchors fault_free_anchors(const PushExperiment& e);

// One scenario on the experiment. Faults on the push, trigger or touchdown clock start that long
// after the event in the run with the scenario's faults of the earlier clocks (the fault-free
// anchors when there are none).
FaultMatrixRow run_fault_scenario(const FaultScenario& s, const PushExperiment& e,
                                  const FaultAnchors& anchors);

// The table, one row per scenario.
std::string format_fault_matrix(const std::vector<FaultMatrixRow>& rows);
std::string fault_matrix_json(const std::vector<FaultMatrixRow>& rows);

struct FaultsOptions {
  std::vector<std::string>
      scenario_paths;           // empty: every file of the shipped hil/experiments/faults/
  std::string experiment_path;  // empty: the built-in paper experiment
  std::string json_path;
  bool progress = true;
  bool list = false;  // read the scenarios and print "<name> <fault> <file>" per line, run nothing
};
[[nodiscard]] int faults_command(const FaultsOptions& options, std::ostream& out,
                                 std::ostream& err);

// The shipped scenarios: hil/experiments/faults/*.yaml of the data directory (installed or the
// source tree, hil/runtime/data_dir.hpp), sorted.
std::vector<std::string> shipped_fault_scenarios();

}  // namespace icub::hil
