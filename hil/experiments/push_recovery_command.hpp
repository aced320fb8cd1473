// `icub-sil push-recovery [EXPERIMENT.yaml]`: the paper's push experiment
// (hil/experiments/push_experiment.hpp) in lockstep over CAN (SIL mode 1) or directly around the
// simulator; the README's main job. Prints one progress line per simulated second on stderr and a
// summary on stdout (trigger time, step length, touchdown time, recovered yes/no), writes the log
// (CSV) and the paper's figures (PNG, hil/plots/plot_push_recovery.py): the ICP's y with the
// support hull and the push, every trigger and touchdown; the capture point at touchdown
// predicted tick by tick against the actual, each step; the CoM with every landed foot; the
// swing foot of each step. Exit status 0 when the
// robot recovered, 1 when not, 2 on bad options, bad files or I/O errors (the message names the
// option or file and field).
//
// CSV columns (world frame, SI; "est" from the controller, the rest from the simulator's truth):
//   time_s, phase (control::Phase: 0 startup, 1 two_feet_balance, 2 shift_com,
//   3 unload_swing, 4 lift_swing, 5 one_foot_balance, 6 step, 7 touchdown, 8 safe_stop), faults,
//   com_{x,y,z}_m, com_ref_{x,y,z}_m, icp_{x,y}_m, icp_est_{x,y}_m, cop_est_{x,y}_m,
//   cp_pred_{x,y}_m (the capture point predicted for touchdown, in the step phase; else nan),
//   target_{x,y}_m (the swing sole's target while stepping; else nan), l_sole_{x,y}_m,
//   r_sole_{x,y,z}_m, swing_ref_{x,y,z}_m (in the step phase; else nan),
//   {l,r}_foot_{x,y}_{min,max}_m (the foot boxes' extent), {l,r}_fz_N (the feet's contact normal
//   forces), push_f{x,y}_N, max_abs_tau_Nm, stance (the controller's stance foot: 0 left,
//   1 right; the other swings), step_index (steps triggered so far, from 1 with the first),
//   l_sole_z_m.
#pragma once

#include <cstdint>
#include <iosfwd>
#include <string>

namespace icub::hil {

struct PushRecoveryOptions {
  std::string experiment_path;     // empty: the built-in defaults (the paper's experiment)
  std::string placement_model;     // empty: the file's; else flip or lip
  bool no_step = false;            // stepping disabled (balancing alone)
  double push_j0_fraction = -1.0;  // >= 0: overrides the file's push (fraction of J0)
  double push_impulse_Ns = -1.0;   // >= 0: overrides the file's push (N s)
  double step_time_s = -1.0;       // > 0: overrides the file's T
  int rate_hz = 0;                 // 1000 or 100: overrides the file's controller rate
  std::int64_t seed = -1;          // >= 0: overrides the file's sensor seed
  double mass_spread = -1.0;       // >= 0: every body's mass x U[1 - s, 1 + s] (seed below)
  std::uint64_t mass_seed = 42;
  // "can": SIL mode 1, the controller behind the RobotInterface over the virtual buses to the
  // simulator's virtual boards (hil/sil/can_loop.hpp); "direct": the controller on the simulator's
  // sensor models in one process. Empty: can, or direct for a 100 Hz controller (the topology's
  // rates are for 1 kHz).
  std::string transport;
  std::string candump_path;  // over CAN: the buses' frames (candump -l; log2asc reads it)
  // "crane": over CAN, the robot's start-up (hanging on the crane, homing in position mode, F/T
  // calibration, lowering, torque mode from gravity compensation, gain ramp); "standing" or
  // empty: the run starts on the ground (the default).
  std::string startup;
  std::string csv_path;
  std::string plot_path;
  bool print_config = false;  // write the effective experiment (YAML) and run nothing
  bool progress = true;
};

[[nodiscard]] int push_recovery_command(const PushRecoveryOptions& options, std::ostream& out,
                                        std::ostream& err);

}  // namespace icub::hil
