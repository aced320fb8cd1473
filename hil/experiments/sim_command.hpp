// `icub-sil sim SCENARIO.yaml [--csv out.csv] [--duration S] [--every N]`: runs a scenario
// (sim/scenario.hpp) with the simulator's gravity-compensated PD posture hold, writes a CSV log at
// the controller period (or every N periods), prints one progress line per simulated second to
// stderr and a summary at the end. Configure-time code: allocates, throws, does I/O.
//
// CSV: one header row of column names with unit suffixes, then one row per logged step, from the
// first step (t = period) on. Columns, world frame unless said otherwise:
//   time_s; base_{x,y,z}_m, base_q{x,y,z,w} (root_link orientation), base_tilt_deg;
//   com_{x,y,z}_m; q_<joint>_rad; tau_cmd_<joint>_Nm (the command after the simulator's
//   saturation) and tau_act_<joint>_Nm (what the actuators apply); {l,r}_contact_f{x,y,z}_N (sum
//   of the foot's corner forces); fn_<corner>_N and slip_<corner> (0/1) for the corners
//   {l,r}_{heel,toe}_{right,left} (heel/toe: the box's x_min/x_max in the sole frame, right/left:
//   its y_min/y_max); max_penetration_m (deepest corner now); push_f{x,y,z}_N; energy terms
//   (sim::EnergyTerms) kinetic_J, gravity_J, pd_spring_J, contact_spring_J, joint_stop_J,
//   total_J; fallen (0/1, latched); then the sensor readings (sim::SensorModel, with the
//   scenario's noise): enc_<joint>_rad, vel_<joint>_radps, trq_<joint>_Nm,
//   {l,r}_ft_f{x,y,z}_N and {l,r}_ft_t{x,y,z}_Nm (sensor frame), imu_q{x,y,z,w},
//   imu_w{x,y,z}_radps, imu_a{x,y,z}_mps2 (IMU frame).
// Numbers are printed with std::to_chars (locale-independent) to `precision` significant digits;
// 17 makes the log bit-exact (the determinism test uses it).
#pragma once

#include <cstdint>
#include <iosfwd>
#include <string>

#include "sim/fall_detector.hpp"
#include "sim/scenario.hpp"
#include "sim/simulator.hpp"
#include "sim/standing.hpp"

namespace icub::hil {

struct SimCommandOptions {
  std::string scenario_path;
  std::string csv_path;       // empty: no CSV
  double duration_s = 0.0;    // > 0 overrides the scenario's duration_s
  int every = 1;              // a CSV row every `every` controller periods, >= 1
  int precision = 10;         // significant digits in the CSV, 1..17
  bool progress = true;       // one line per simulated second on the error stream
  bool print_config = false;  // write the effective scenario (YAML) and run nothing
};

struct SimRunSummary {
  double simulated_s = 0.0;
  double wall_s = 0.0;
  double real_time_factor = 0.0;  // simulated / wall
  double max_penetration_m = 0.0;
  sim::FallStatus fall;  // the first fall, or not fallen
  double fall_time_s = -1.0;
  std::int64_t steps = 0;        // controller periods run
  std::int64_t rows = 0;         // CSV rows written (header excluded)
  sim::StandingStatus standing;  // at the last step (sim/standing.hpp)
  sim::StandingConfig standing_config;
  sim::Divergence divergence = sim::Divergence::kNone;  // the run stopped there
  double diverged_at_s = -1.0;
};

// Runs a loaded scenario for duration_s (the scenario's when <= 0). Writes the CSV to csv and
// progress lines to progress when they are not null. The CSV depends only on the scenario and
// the arguments: the same inputs give the same bytes.
SimRunSummary run_scenario(const sim::Scenario& scenario, double duration_s, int every,
                           int precision, std::ostream* csv, std::ostream* progress);

// One line: "<file>: 10.000 s simulated in 0.62 s (real-time factor 16.1), max penetration
// 0.596 mm, fall detected: no; at the end: standing on two feet since 1.001 s (...)" (the
// standing monitor of sim/standing.hpp at the last step, or why the robot is not standing).
std::string format_summary(const std::string& source, const SimRunSummary& summary);

// The command: validates the options, loads the scenario, runs it, writes the CSV file and
// prints the summary on out. Errors (bad options, scenario errors, unwritable CSV) go to err
// with a non-zero return.
[[nodiscard]] int sim_command(const SimCommandOptions& options, std::ostream& out,
                              std::ostream& err);

}  // namespace icub::hil
