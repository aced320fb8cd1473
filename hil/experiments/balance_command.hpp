// `icub-sil balance`: the balancing controller (control/controller.hpp) around the simulator, in
// one process, lockstep, no CAN (hil/sil/inprocess_loop.hpp). Stands on two feet, optionally moves
// onto the left foot (the paper's set-up sequence), optionally takes a lateral push on the chest,
// prints one progress line per simulated second on stderr and a summary on stdout, writes a CSV
// log and a PNG plot (hil/plots/plot_balance.py).
// Configure-time code: allocates, throws, does I/O; the loop's tick does not allocate.
//
// Options (icub-sil balance --help):
//   --duration S         simulated seconds (default 8; without it the run is extended to 3 s
//                        after the push's end, or after its step's touchdown, so that it is judged)
//   --one-foot-at S      request one-foot balance at S (default 0.5; negative: stay on two feet)
//   --push-impulse NS    push impulse, N s (default 0: no push); rectangular, 0.1 s, on the chest
//   --push-j0 F          push impulse as a fraction of J0 = m w0 r_max (m: total mass, w0 =
//                        sqrt(g / z0) with z0 the CoM height at start, r_max: the controller's CoP
//                        reach toward the push, 0.02 m); excludes --push-impulse
//   --push-at S          push start (default: 2 s after one-foot balance is reached; on two feet
//                        at 2 s; no push when one-foot balance is requested but never reached)
//   --push-direction X Y world direction of the push (default 0 -1: toward the robot's right)
//   --seed N             sensor noise seed (default 1)
//   --csv FILE           write the log; --every N: a row every N controller periods (default 1);
//                        --precision D: significant digits (default 10; 17 is bit-exact)
//   --plot FILE.png      plot the run (needs python3 with matplotlib; warns and skips without)
//   --quiet              no progress lines
//
// Summary: phases reached with their times, whether one-foot balance was held to the end, the
// right foot's minimum clearance in one-foot balance, the minimum ICP margin inside the support
// (the left foot in lift and one-foot balance; the convex hull of both feet before), the largest
// torque step per tick, the push and whether it was rejected (recovered, hil/experiments/
// recovery.hpp: standing 3 s after the push's end or its step's touchdown, no fall, no safe stop,
// no divergence), faults, whether the robot stands at the end (sim/standing.hpp, and why not),
// wall time and real-time factor. Exit status 1 when the robot falls or the controller ends in
// safe stop (the summary says which), 2 on bad options or I/O errors.
//
// CSV: a header row, then one row per logged tick from t = one period on; world frame, SI.
// "true" values come from the simulator, "est" from the controller's estimator.
//   time_s; phase (0 startup, 1 two_feet_balance, 2 shift_com, 3 unload_swing,
//   4 lift_swing, 5 one_foot_balance, 6 step, 7 touchdown, 8 safe_stop); faults (control::FaultBit
//   mask, sticky); com_{x,y,z}_m (true), com_est_{x,y,z}_m, com_ref_{x,y,z}_m; icp_{x,y}_m (true),
//   icp_est_{x,y}_m; cop_est_{x,y}_m (global CoP from the F/T sensors), cop_qp_{x,y}_m (the
//   contact-wrench QP's global CoP); {l,r}_fn_est_N (estimated normal forces), {l,r}_fz_N (true:
//   the sum of the foot's corner forces); r_clearance_m (lowest right-foot corner above the
//   ground, true); l_foot_y_{min,max}_m (the left foot box's lateral extent, true);
//   push_f{x,y,z}_N; max_abs_tau_Nm; tau_cmd_<joint>_Nm (the controller's command).
// Numbers are printed with std::to_chars (locale-independent): the same options give the same
// bytes.
#pragma once

#include <array>
#include <cstdint>
#include <iosfwd>
#include <string>

#include "control/command.hpp"
#include "sim/fall_detector.hpp"
#include "sim/simulator.hpp"
#include "sim/standing.hpp"

namespace icub::hil {

struct BalanceOptions {
  double duration_s = 0.0;        // > 0: simulated seconds; <= 0: 8 s, extended to judge a push
  double one_foot_at_s = 0.5;     // < 0: stay on two feet
  double push_impulse_Ns = 0.0;   // > 0: push impulse
  double push_j0_fraction = 0.0;  // > 0: push impulse = this times J0 (instead of push_impulse_Ns)
  double push_at_s = -1.0;        // >= 0: push start; < 0: the default described above
  std::array<double, 2> push_direction_xy{0.0, -1.0};  // world, normalised by the command
  std::uint64_t seed = 1;
  int rate_hz =
      1000;  // the controller's profile: 1000 or 100 Hz (control::controller_config_100hz)
  std::string csv_path;   // empty: no CSV (unless a plot needs one: then a temporary file)
  std::string plot_path;  // empty: no plot
  int every = 1;          // a CSV row every `every` controller periods, >= 1
  int precision = 10;     // significant digits in the CSV, 1..17
  bool progress = true;   // one line per simulated second on the error stream
};

inline constexpr int kNumPhases = control::kNumPhases;

struct BalanceSummary {
  double simulated_s = 0.0;
  double wall_s = 0.0;
  double real_time_factor = 0.0;
  bool duration_extended = false;  // the default 8 s were extended to judge the push
  std::int64_t rows = 0;           // CSV rows (header excluded)

  // First entry into each phase (index: control::Phase), s; < 0: never.
  std::array<double, kNumPhases> phase_entered_s{-1.0, -1.0, -1.0, -1.0, -1.0,
                                                 -1.0, -1.0, -1.0, -1.0};
  control::Phase final_phase = control::Phase::kStartup;
  std::uint32_t faults = 0;  // the last command's (sticky) fault mask

  double one_foot_requested_s = -1.0;  // < 0: not requested
  bool one_foot_held = false;          // reached and kept to the end, no fall
  double one_foot_hold_s = 0.0;        // time spent in one-foot balance
  double min_right_clearance_m = 0.0;  // in one-foot balance (valid when one_foot_hold_s > 0)
  // Minimum ICP margin inside the support (true ICP, true foot poses; negative: outside), m.
  // Single: the left foot in lift_swing and one_foot_balance; double: the convex hull of both
  // feet in two_feet_balance, shift_com, unload_swing. Valid when *_ticks > 0.
  double min_icp_margin_single_m = 0.0;
  std::int64_t single_support_ticks = 0;
  double min_icp_margin_double_m = 0.0;
  std::int64_t double_support_ticks = 0;
  // Largest |tau_k - tau_{k-1}| over joints and ticks (from the controller's second tick on).
  double max_torque_step_Nm = 0.0;
  int max_torque_step_joint = -1;
  double max_torque_step_time_s = 0.0;

  // The push.
  double j0_Ns = 0.0;  // m w0 r_max at start
  double push_impulse_Ns = 0.0;
  std::array<double, 2> push_direction_xy{0.0, -1.0};
  bool push_applied = false;  // scheduled and started within the run
  double push_start_s = -1.0;
  double push_duration_s = 0.1;
  bool push_judged = false;    // the run lasted until 3 s after the push's end (or its step's)
  bool push_rejected = false;  // recovered (hil/experiments/recovery.hpp)
  double push_judged_at_s = -1.0;
  sim::StandingStatus push_standing;   // then
  std::uint32_t push_failures = 0;     // RecoveryFailure bits (0: recovered or not yet judged)
  double push_settle_speed_mps = 0.0;  // true CoM horizontal speed then
  double push_com_excursion_m = 0.0;   // max horizontal CoM distance from its pre-push place
  double push_min_icp_margin_m = 0.0;  // min ICP margin from the push's start on

  sim::FallStatus fall;  // the first fall, or not fallen
  double fall_time_s = -1.0;
  double safe_stop_s = -1.0;  // first entry into safe stop; < 0: never
  double diverged_s = -1.0;   // when the simulator's state left physics; < 0: never
  sim::Divergence divergence = sim::Divergence::kNone;
  sim::StandingStatus standing_at_end;  // the standing monitor at the last tick
};

// Runs the loop. csv/progress may be null. Throws std::invalid_argument on bad options (the
// message names the option).
BalanceSummary run_balance(const BalanceOptions& options, std::ostream* csv,
                           std::ostream* progress);

// The multi-line summary (ends with a newline).
std::string format_balance_summary(const BalanceSummary& summary);

// The command: validates the options, checks the output files can be written, runs, writes the
// CSV, plots, prints the summary on out. Returns 0, 1 (fall or safe stop), 2 (bad options or I/O
// errors, message on err naming the option or file).
[[nodiscard]] int balance_command(const BalanceOptions& options, std::ostream& out,
                                  std::ostream& err);

// Runs hil/plots/plot_balance.py on a CSV: true when the PNG was written; false with a warning on
// err when python3 or matplotlib is not available; throws std::runtime_error when the script fails
// otherwise.
[[nodiscard]] bool plot_balance(const std::string& csv_path, const std::string& png_path,
                                std::ostream& err);

}  // namespace icub::hil
