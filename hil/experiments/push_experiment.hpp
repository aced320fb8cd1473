// The paper's push-recovery experiment (Dafarra et al. 2016, section IV), in one process,
// lockstep, no CAN (hil/sil/inprocess_loop.hpp): two feet -> one-foot balance on the stance foot
// (the left by default) -> a push on the chest, by default toward the right (the swing foot's
// side) 1.35 s after one-foot balance is reached, strong enough to bring the ICP out of the foot
// -> the step (or, with stepping disabled, the fall) -> rest on two feet. Read from an experiment
// file or defaults; judged from the simulator's truth. Used by `icub-sil push-recovery`, `icub-sil
// push-sweep` and the tests. Configure-time code allocates and throws; the loop's ticks do not
// allocate.
//
// Experiment file: a simulator scenario file (sim/scenario.hpp: sim, sensors, mismatch, fall;
// its pushes, duration_s, initial and posture_hold are refused: the push, the length, the start
// and the balance are the experiment's) with one more section. Every number has a stated range
// (docs/design.md "Inputs"):
//
//   experiment:
//     one_foot_at_s: 0.5            # request one-foot balance at this time, s (>= 0)
//     stance: left                  # the foot it stands on, left or right (the other steps),
//                                   # or two_feet: no one-foot balance, the push comes on two
//                                   # feet (push: timed at_s, the run's time; a pushes: entry
//                                   # any timing but after_one_foot_s; one_foot_at_s refused)
//     rate_hz: 1000                 # the controller's profile, 1000 or 100
//     push:                         # one push, or a pushes: list (not both)
//       after_one_foot_s: 1.35      # push start, counted from one-foot balance reached, s
//       at_s: 2.0                   # instead, with stance two_feet only: the run's time, s
//       j0_fraction: 1.8            # impulse as a fraction of J0 = m w0 r_max, or ...
//       bound_fraction: 0.8         # ... of the strategy's bound for the support at its start
//                                   # (J1 where a step gains, else J0; feet loaded then), or ...
//       impulse_Ns: 4.4             # ... an impulse in N s (give one of them)
//       duration_s: 0.1             # rectangular force profile, s (0, 10], >= a sub-step
//       direction: [0, -1]          # world xy, normalised, non-zero
//       link: chest                 # a body or frame name (as in scenario pushes)
//       point_m: [0, 0, 0]          # in that link's URDF frame, m
//     pushes:                       # instead of push: 1 to 16 pushes, push:'s keys each
//       - {after_one_foot_s: 1.35, j0_fraction: 1.8}
//       - {after_touchdown_s: 1, impulse_Ns: 3, direction: [1, 0]}
//                                   # and exactly one timing, a delay in [0, 3600] s: at_s (the
//                                   # run's time), after_one_foot_s, after_trigger_s (+ trigger:
//                                   # n, the n-th step trigger), after_touchdown_s (+ touchdown:
//                                   # n, the n-th touchdown); n in [1, 100], default 1
//     stepping: true                # false: balancing alone
//     placement_model: flip         # flip (eq. 8, every tick) or lip (eq. 7, at the trigger)
//     step_time_s: 0.55             # T, s
//     trigger_angular_momentum_gain: 1   # control::StepConfig's (>= 0; 0: the ICP alone)
//     gain_ramp_s: 0                # control::ControllerConfig's activation gain ramp, s
//                                   # (finite, >= 0; 0: off; one_foot_at_s waits for its end)
//     settle_s: 3.0                 # standing is judged this long after the last touchdown
//                                   # or the last push's end, whichever is later, s (>= 3:
//                                   # "recovered", hil/experiments/recovery.hpp)
//     max_duration_s: 30            # the run never goes longer, s (0, 3600]; every push must
//                                   # end within it
//   controller:                     # any control::ControllerConfig field, as in the robot
//     momentum:                     # configuration file (hil/runtime/robot_config.hpp,
//       com_kp_1ps2: 50             # docs/DEPLOYMENT.md); absent keys keep the defaults
//
// The experiment's stepping, placement_model, step_time_s, trigger_angular_momentum_gain and
// gain_ramp_s set controller.step.enabled, .step.model, .step.swing.step_time_s,
// .step.trigger_angular_momentum_gain and .gain_ramp_s (a file gives one or the other); the
// controller's period_s is experiment.rate_hz's.
// Push n is the list's n-th entry; pushes may overlap in time (their forces add). The judgement
// waits for every push under way or due (an after_one_foot_s push from the start), not for an
// event that has not happened: a push whose event does not come before the run ends (judged,
// fallen, out of time), or comes too late for the push to end by max_duration_s, is never applied
// and the run is an error, never a recovery (push_missed()). A list push's j0_fraction is of J0
// toward its own direction at its start. push-sweep takes one push: after one-foot balance, or at_s
// with stance two_feet (its stances replace the file's, push_sweep_command.hpp); the SIL
// processes (icub-sil sil) one push after one-foot balance; push-recovery's --push-j0 and
// --push-impulse one push. From two feet J0 is the CoP's reach in the hull of both feet's control
// rectangles from the CoM at the run's start (hil/experiments/push_bounds.hpp).
// Errors name the file, line, field and what was expected (firmware_if/yaml_reader.hpp).
#pragma once

#include <array>
#include <cstdint>
#include <iosfwd>
#include <string>
#include <vector>

#include "control/capture_point.hpp"
#include "control/command.hpp"
#include "control/controller_config.hpp"
#include "hil/experiments/recovery.hpp"
#include "sim/fall_detector.hpp"
#include "sim/scenario.hpp"
#include "sim/simulator.hpp"
#include "sim/standing.hpp"

namespace icub::hil {

inline constexpr int kMaxExperimentPushes = 16;

// When a push starts: delay_s after its event.
enum class PushTiming : std::uint8_t {
  kAfterOneFoot,   // one-foot balance reached
  kAt,             // the run's start (absolute time)
  kAfterTrigger,   // the event-th step trigger
  kAfterTouchdown  // the event-th touchdown
};

struct ExperimentPush {
  PushTiming timing = PushTiming::kAfterOneFoot;
  double delay_s = 1.35;
  int event = 1;             // kAfterTrigger, kAfterTouchdown: which one, from 1
  double j0_fraction = 1.8;  // > 0: the impulse is this times J0 (impulse_Ns unused)
  // > 0: the impulse is this times the strategy's bound for the support at the push's start
  // (AppliedPush::strategy_bound_Ns; j0_fraction and impulse_Ns unused).
  double bound_fraction = 0.0;
  double impulse_Ns = 0.0;
  double duration_s = 0.1;
  std::array<double, 2> direction_xy{0.0, -1.0};  // unit
  int body = -1;                                  // -1: the chest frame's body
  std::string link = "chest";
  model::Vec3 point_m = model::Vec3::Zero();    // in the link's URDF frame (the file's)
  model::Vec3 point_B_m = model::Vec3::Zero();  // the same point in its body's frame
};

// "one-foot balance", "trigger 2", "touchdown 1", "t = 0" (a push's event, for messages).
std::string push_event_name(const ExperimentPush& p);

struct PushExperiment {
  std::string source;  // the file read ("" for the built-in defaults)
  std::string description = "the paper's push experiment";
  double one_foot_at_s = 0.5;
  model::Foot stance = model::Foot::kLeft;
  // stance: two_feet: no one-foot request, the pushes on two feet (stance unused).
  bool two_feet = false;
  int rate_hz = 1000;
  // push: is pushes[0]; a pushes: list, every entry (1 to kMaxExperimentPushes).
  std::vector<ExperimentPush> pushes{ExperimentPush{}};
  bool push_list = false;  // the file gave pushes: (the dump writes the list back)
  bool stepping = true;
  control::PlacementModel placement_model = control::PlacementModel::kFlip;
  double step_time_s = 0.55;
  double trigger_angular_momentum_gain = control::StepConfig{}.trigger_angular_momentum_gain;
  double gain_ramp_s = control::ControllerConfig{}.gain_ramp_s;
  double settle_s = kMinSettle_s;
  double max_duration_s = 30.0;
  // The controller: section's fields over the defaults (its period and the five fields above
  // are the experiment's: experiment_controller_config).
  control::ControllerConfig controller;
  sim::Scenario scenario;  // simulator, sensors (seed), mismatch, fall thresholds
};

// Reads and validates an experiment file; throws std::runtime_error naming the file and field.
PushExperiment load_push_experiment(const std::string& path);
PushExperiment parse_push_experiment(const std::string& yaml_text, const std::string& source);

// The controller configuration the experiment runs: the controller: section with the rate's
// period, stepping, model, T, the trigger's angular-momentum gain and the gain ramp.
control::ControllerConfig experiment_controller_config(const PushExperiment& e);

// The controller's rate (100 or 1000 Hz) and with it the plant's period, its physics sub-step kept
// (a command line's --rate over a file's rate_hz).
void set_rate(PushExperiment& e, int rate_hz);

// The effective experiment as YAML (`--print-config`): the experiment section with every key (the
// push's impulse as j0_fraction or impulse_Ns, whichever sets it), the controller section with
// every field of experiment_controller_config(e), and the scenario sections the experiment uses
// (sim, sensors, mismatch, fall; sim/scenario_dump.hpp). Numbers read back as the same double.
std::string experiment_yaml(const PushExperiment& e);

// One push of the run, as applied (or not).
struct AppliedPush {
  PushTiming timing = PushTiming::kAfterOneFoot;  // what it waited for, and how long after
  double delay_s = 0.0;
  int event = 1;
  double event_s = -1.0;  // when its event happened (< 0: never)
  bool applied = false;
  bool too_late = false;  // due, but it would not have ended by max_duration_s: not applied
  double start_s = -1.0;
  double end_s = -1.0;
  double impulse_Ns = 0.0;
  std::array<double, 2> direction_xy{0.0, 0.0};
  // The feet on the ground at the start (bit 0 the left, bit 1 the right: a contact force above
  // 1% of the weight) and the true ICP's margin inside their support (one foot's box or the hull
  // of both), m; negative: outside.
  std::uint8_t feet = 0;
  double icp_margin_m = 0.0;
  // The bounds toward the push for that support (hil/experiments/push_bounds.hpp; on two feet
  // about the CoM then), N s: J0, J1, and the strategy's, J1 where a first step gains, else J0.
  double support_j0_Ns = 0.0;
  double support_j1_Ns = 0.0;
  double strategy_bound_Ns = 0.0;
};

inline constexpr int kMaxRecordedSteps = 16;

// One step of the run, as the controller planned and took it.
struct StepRecord {
  double trigger_s = -1.0;  // the controller's trigger (from two feet: the weight shift's start)
  model::Foot stance = model::Foot::kLeft;  // the foot it stood on (the other stepped)
  // The plan at the trigger (control/step_plan.hpp): the ICP's distance outside the support, m;
  // the steps it needed to capture (0: not within control::kMaxPlanSteps, a best-effort step);
  // how far outside the support, along the ICP's direction from it, the ICP could have been and
  // still be captured within control::kMaxPlanSteps, m (control::capturable_distance_m).
  double icp_excess_m = 0.0;
  int steps_to_capture = 0;
  double capturable_m = 0.0;
  double step_time_s = 0.0;                            // T
  Eigen::Vector2d target_W = Eigen::Vector2d::Zero();  // the swing sole's final target, xy
  double touchdown_s = -1.0;                           // < 0: never
  Eigen::Vector2d landed_W = Eigen::Vector2d::Zero();  // the swing sole origin then, xy
  double landing_error_m = 0.0;                        // |landed - target|
  double icp_margin_m = 0.0;  // the true ICP's margin inside the feet's hull then (< 0: outside)
};

struct PushResult {
  double simulated_s = 0.0;
  double wall_s = 0.0;
  std::int64_t rows = 0;  // CSV rows written

  // The bounds (hil/experiments/push_bounds.hpp) at the start of the run, toward the push: r_max
  // the CoP's reach in the support along the push direction; J0, J1, J2 balancing alone, one and
  // two steps.
  double omega0 = 0.0;
  double r_max_m = 0.0;
  double j0_Ns = 0.0;
  double j1_Ns = 0.0;
  double j2_Ns = 0.0;
  double impulse_Ns = 0.0;

  double one_foot_reached_s = -1.0;  // < 0: never (then no push)
  // push_start_s, push_applied, impulse_Ns above and push_end_s below: push 1's (pushes[0]).
  double push_start_s = -1.0;
  bool push_applied = false;
  // Every push (experiment.pushes order): num_pushes of them.
  std::array<AppliedPush, kMaxExperimentPushes> pushes{};
  int num_pushes = 0;
  int pushes_applied = 0;
  double pushes_end_s = -1.0;  // the latest end of an applied push (< 0: none)

  bool triggered = false;
  double trigger_s = -1.0;
  bool touched_down = false;
  double touchdown_s = -1.0;
  Eigen::Vector2d swing_start_W = Eigen::Vector2d::Zero();   // swing sole origin at the trigger
  Eigen::Vector2d landed_W = Eigen::Vector2d::Zero();        // swing sole origin at touchdown
  Eigen::Vector2d final_target_W = Eigen::Vector2d::Zero();  // the target when it froze
  double step_length_m = 0.0;                                // |landed - stance sole origin|, xy
  double step_travel_m = 0.0;                                // |landed - swing_start|, xy
  double landing_error_m = 0.0;                              // |landed - final target|, xy
  bool target_clamped = false;  // the final target was clamped to the reachable set
  // The true ICP's margin inside the hull of both feet at touchdown (negative: outside), m.
  double icp_margin_at_touchdown_m = 0.0;
  // The predicted capture point at touchdown: at the trigger and at the last swing tick, and
  // the actual ICP at touchdown, world xy, m.
  Eigen::Vector2d predicted_cp_at_trigger_W = Eigen::Vector2d::Zero();
  Eigen::Vector2d predicted_cp_last_W = Eigen::Vector2d::Zero();
  Eigen::Vector2d icp_at_touchdown_W = Eigen::Vector2d::Zero();

  // Every step (the first kMaxRecordedSteps of num_steps).
  std::array<StepRecord, kMaxRecordedSteps> steps{};
  int num_steps = 0;

  double push_end_s = -1.0;        // the push's end (< 0: no push)
  double last_touchdown_s = -1.0;  // the last step's touchdown (touchdown_s for a single step)

  // Recovered (hil/experiments/recovery.hpp): standing judged settle_s after the last touchdown
  // or the last push's end, whichever is later; never with a push not applied (push_missed()).
  bool judged = false;
  double judged_at_s = -1.0;
  sim::StandingStatus standing;   // then (sim/standing.hpp)
  double settle_speed_mps = 0.0;  // true CoM horizontal speed then
  double com_margin_m = 0.0;      // the CoM's margin inside the hull of the feet in contact then
  double base_tilt_deg = 0.0;     // root_link's z axis to the world's z then
  bool recovered = false;         // recovered(): judged standing, no fall, safe stop, divergence
  std::uint32_t recovery_failures = 0;  // RecoveryFailure bits (0: recovered, or not yet judged)
  sim::StandingStatus standing_end;     // the standing monitor at the run's last tick
  double diverged_s = -1.0;             // when the simulator's state left physics, or -1
  sim::Divergence divergence = sim::Divergence::kNone;  // how

  sim::FallStatus fall;       // the first fall (base low or tilted, or a link other than the soles
  double fall_time_s = -1.0;  // touching: the only-soles-touch criterion)
  double safe_stop_s = -1.0;
  control::Phase final_phase = control::Phase::kStartup;
  std::uint32_t faults = 0;
  // Over CAN (PushTransport::kCan): what went over the buses.
  struct Can {
    bool used = false;
    const char* how = "lockstep, virtual buses";  // the SIL mode's transport (static text)
    bool host_counters = true;  // the host's counters below are known (one process)
    int buses = 0;
    std::int64_t crane_cycles = 0;  // periods on the crane: the boards' start-up
    std::uint64_t frames = 0;       // on all the wires
    double busiest_load = 0.0;      // measured busy time / simulated time, the busiest bus
    std::string busiest_bus;
    std::uint64_t setpoint_frames = 0;
    std::uint64_t rejected = 0;  // frames the host's decoder refused, all buses
    std::uint64_t unknown_source = 0;
    std::uint64_t send_failures = 0;
    std::uint64_t candump_lost = 0;  // log records overwritten (the log's capacity)
    // The crane start-up (PushRunOptions::crane_startup): when each phase ended, simulated s
    // (boards, homing, calibration, lowering, torque switch), and the F/T offsets it found
    // (left, right: force N, torque N m, sensor frame).
    bool crane_startup = false;
    std::array<double, 5> startup_phase_end_s{};
    std::array<std::array<double, 6>, 2> ft_offsets{};
  } can;
};

// How the controller meets the simulator: directly in one process (the sweeps' and most tests'
// way), or over CAN in lockstep (SIL mode 1, hil/sil/can_loop.hpp: RobotInterface, virtual buses,
// virtual boards).
enum class PushTransport : std::uint8_t { kInProcess, kCan };
struct PushRunOptions {
  PushTransport transport = PushTransport::kInProcess;
  std::ostream* candump = nullptr;  // over CAN: the buses' frames, candump -l format
  // Over CAN: the crane start-up (hanging, homing, F/T calibration, lowering, torque switch,
  // gain ramp) instead of starting on the ground; the experiment's times count from its end.
  bool crane_startup = false;
};

// Runs the experiment. csv / progress may be null (progress: one line per simulated second).
PushResult run_push_experiment(const PushExperiment& e, std::ostream* csv, std::ostream* progress,
                               const PushRunOptions& run = {});

// Multi-line summary (trigger time, step length, touchdown time, recovered yes/no, ...).
std::string format_push_result(const PushExperiment& e, const PushResult& r);

// A pushes list's first push not applied although the run did not end in a fall, a safe stop or a
// divergence (its event did not happen, or came too late; a push with no impulse aside), or -1;
// with the message saying why ("push 2 never
// applied: its event (touchdown 2) did not happen"). Such a run is an error, never a recovery.
int push_missed(const PushExperiment& e, const PushResult& r, std::string* why = nullptr);

}  // namespace icub::hil
