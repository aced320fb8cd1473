// The fault matrix (docs/FAULTS.md): each fault scenario (hil/experiments/faults/*.yaml) applied to
// the paper's push experiment in SIL mode 1 (lockstep over CAN), and judged: detected within its
// bound (when it has one), the reaction as documented (ride through, degrade, safe stop; a safe
// stop within the controller's ride-through allowance after the detection), no non-finite or
// over-limit torque ever commanded, and the push recovered where the scenario says it must.
//
//   icub-sil faults [SCENARIO.yaml ...] [--experiment FILE] [--json FILE] [--quiet]
//
// prints the matrix (fault, bound, measured latency, reaction expected and seen, outcome); exit 0
// when every row passes, 1 when one fails, 2 for bad files or options.
#pragma once

#include <iosfwd>
#include <string>
#include <vector>

#include "hil/experiments/push_experiment.hpp"
#include "hil/sil/fault_injector.hpp"
#include "hil/sil/fault_scenario.hpp"

namespace icub::hil {

struct FaultMatrixRow {
  FaultScenario scenario;
  FaultObservation observed;
  PushResult push;
  FaultReaction reaction = FaultReaction::kRideThrough;  // what happened
  double latency_s = -1.0;                               // detected - start (-1: not detected)
  bool detected_ok = false, reaction_ok = false, torques_ok = false, recovery_ok = false;
  bool pass() const noexcept { return detected_ok && reaction_ok && torques_ok && recovery_ok; }
  std::string why;  // the failed checks, in words
};

// When the experiment's push starts (the set-up without faults is deterministic), s.
double push_start_s(const PushExperiment& e);

// One scenario on the experiment; push_start_s from push_start_s(e) (faults "from push").
FaultMatrixRow run_fault_scenario(const FaultScenario& s, const PushExperiment& e,
                                  double push_start_s);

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
