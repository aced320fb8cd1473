// The robot's boards in simulation: joint, strain (F/T) and inertial boards that speak the CAN
// protocol (firmware_if/PROTOCOL.md) on the buses of a topology, as the real ones do. They own
// their joints and sensors: a joint board applies the torque setpoints it reads (word address-1
// of 0x10F) in torque mode, holds position in position mode (a PID whose reference POSITION_MOVE
// moves), runs the setpoint watchdog, answers polling commands and streams feedback and STATUS at
// its rates (STATUS also at once on a change, rate-limited); the sensor boards stream the
// simulator's F/T and IMU readings. Tests inject faults on them.
//
// What the host's safety assumes of the real boards' firmware (docs/design.md, real-time rules;
// docs/FAULTS.md), modelled here:
//   - the setpoint watchdog: in torque mode, no setpoint for watchdog_s ends in a position hold
//     at the angle at expiry with the position mode's gains (the robot keeps standing while the
//     host is away), SetpointExpired in the fault word and STATUS in position mode; the board
//     stays there (SET_CONTROL_MODE ignored) until CONTROLLER_IDLE;
//   - a switch from torque to position mode (the host's SET_CONTROL_MODE or the watchdog) is
//     bumpless: the hold's integral starts at the torque setpoint the board holds (clamped to the
//     integral limit), so the hold carries the gravity load at once instead of sagging.
//
// One lockstep cycle at time t (hil/ drives it; docs/design.md, data flow):
//   send(t, readings)        the boards' periodic frames for this cycle
//   ... the bus runs, the host reads, the controller updates, the host writes ...
//   receive(t + period)      setpoints and polling; replies queued for the next bus run
//   torque_command()         what the boards apply to the simulator over the next period (their
//                            position loops advance by one period)
// Construction allocates; send/receive/torque_command are noexcept and heap-free.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include "firmware_if/protocol.hpp"
#include "firmware_if/topology.hpp"
#include "firmware_if/transport.hpp"
#include "model/model.hpp"
#include "sim/sensors.hpp"

namespace icub::hil {

// The position mode's PID, the one set of gains of every hold: the crane start-up's homing and
// hanging, the host's shut-down and the watchdog's hold. Standing in position mode, the two
// ankles hold the robot as an inverted pendulum, 2 kp against m g h = 33 kg 9.81 m/s^2 0.55 m =
// 178 N m/rad (at kp = 100 it tips over; at 500 the legs sag 0.2 deg before the integral takes
// the load). Hanging, the integral takes the gravity loads (1-5 N m at the hips, shoulders and
// torso): the hold is within 0.1 deg 3 s after homing (0.3 deg documented). Stable with margin: a
// joint of inertia J (up to 2.5 kg m^2, the torso pitch swinging the lower body) needs
// ki < (kd + URDF damping) kp / J = 4400. On one foot a single ankle carries the robot
// (J = m h^2 = 10 kg m^2): a rigid body needs kd (kp - m g h) > J ki, 3.2x over at kd 20; the
// legs' own compliance takes most of that margin: at kd 10 (1.6x on paper) the one-foot hold
// sways with a growing amplitude in simulation (e-fold in about 7 s), at 20 it does not.
inline constexpr double kPositionKp_Nmprad = 500.0;
inline constexpr double kPositionKd_Nmsprad = 20.0;
inline constexpr double kPositionKi_Nmpradps = 200.0;
// Above the standing robot's static joint loads, so that a hold started from the torques that
// carried them (bumpless) keeps carrying them: in the paper's run the largest is the stance hip
// roll's 27.5 N m on one foot (two feet: 6.2 N m, a hip roll); below the legs' 37 N m limit. A
// joint's integral is also capped at its own torque limit (the arms' 12-20 N m).
inline constexpr double kPositionIntegralLimit_Nm = 35.0;

struct VirtualBoardParams {
  firmware_if::FirmwareVersion firmware{
      0x0B, 2, 1, 0, firmware_if::kProtocolMajor, firmware_if::kProtocolMinor, true};
  // Position mode: tau = kp (r - q) + kd (rdot - qdot) + I, r the reference (the angle at entry
  // into position mode, at CONTROLLER_RUN or at the watchdog's expiry, then where POSITION_MOVE
  // takes it), I the integral of ki (r - q) dt clamped to +-min(position_integral_limit_Nm, the
  // joint's torque limit). I starts at 0 at CONTROLLER_RUN and on entry into position mode from
  // idle, at the held torque setpoint on entry from torque mode (bumpless). ki = 0: a PD with
  // that constant feed-forward.
  double position_kp_Nmprad = kPositionKp_Nmprad;
  double position_kd_Nmsprad = kPositionKd_Nmsprad;
  double position_ki_Nmpradps = kPositionKi_Nmpradps;  // N m/(rad s)
  double position_integral_limit_Nm = kPositionIntegralLimit_Nm;
};

class VirtualJointBoard {
 public:
  VirtualJointBoard(const firmware_if::BoardConfig& config, firmware_if::CanTransport& port,
                    double control_rate_hz, double torque_limit_Nm,
                    const VirtualBoardParams& params);

  void send(double now_s, double q_rad, double qdot_radps, double tau_measured_Nm) noexcept;
  // Takes the frames that arrived (polling, setpoints) and moves the position reference to now_s.
  // Torque setpoints are applied in torque mode and stored, not applied, in position mode (both
  // while running): a switch to torque mode then starts from the last one, without a jump; the
  // setpoint watchdog runs in torque mode only, from the last setpoint's time. POSITION_MOVE is
  // taken in position mode while running, ignored otherwise.
  // In torque mode the watchdog then checks the last setpoint's age (expiry: the position hold).
  void receive(double now_s) noexcept;
  // The torque the board applies now, N m (0 when idle, unpowered, faulted or silent).
  double torque_Nm(double q_rad, double qdot_radps) const noexcept;
  // torque_Nm, then the position loop's integral advanced by one period (the board's control
  // step, once per period).
  double control(double q_rad, double qdot_radps) noexcept;

  // Fault injection. A fault bit other than SetpointExpired puts the board in hwFault (motor
  // off) until CONTROLLER_IDLE then CONTROLLER_RUN; SetpointExpired alone acts as the watchdog's
  // expiry (the position hold, from torque mode); silent: it neither sends nor drives (a
  // dead board); reset: power-cycled (idle, no broadcast policy, faults cleared).
  void inject_fault(std::uint32_t fault_bits) noexcept;
  void set_silent(bool silent) noexcept { silent_ = silent; }
  void reset() noexcept;
  // Encoder faults on the reported position (the board still drives from the true one): an
  // offset added from now on (a change of it is a jump; 0 clears it), or a fixed value reported
  // instead of the position (an out-of-range reading; NaN clears it).
  void inject_position_offset(double rad) noexcept { position_offset_rad_ = rad; }
  void inject_position_value(double rad) noexcept { position_value_rad_ = rad; }

  firmware_if::ControlMode mode() const noexcept { return mode_; }
  bool running() const noexcept { return running_; }
  std::uint32_t fault_word() const noexcept { return fault_word_; }
  double setpoint_Nm() const noexcept { return setpoint_Nm_; }
  double last_setpoint_s() const noexcept { return last_setpoint_s_; }
  // Setpoints taken in torque mode (applied) and in position mode (stored).
  std::uint64_t setpoints_received() const noexcept { return setpoints_; }
  std::uint64_t setpoints_stored() const noexcept { return stored_setpoints_; }
  // Position mode: the reference r (rad) and its rate (rad/s), whether a POSITION_MOVE is under
  // way, and the integral term I (N m).
  double position_reference_rad() const noexcept { return ref_rad_; }
  double position_reference_rate_radps() const noexcept { return ref_rate_radps_; }
  bool moving() const noexcept { return move_duration_s_ > 0.0; }
  double position_integral_Nm() const noexcept { return integral_Nm_; }
  const firmware_if::BoardConfig& config() const noexcept { return config_; }

 private:
  void status_changed(double now_s) noexcept;
  void send_frame(const firmware_if::CanFrame& f) noexcept;
  // Reference = the last position, no move; the integral at `integral_Nm`, clamped.
  void hold_here(double integral_Nm = 0.0) noexcept;
  void enter_mode(double now_s, firmware_if::ControlMode mode) noexcept;  // bumpless from torque
  void expire(double now_s) noexcept;  // the watchdog's expiry: SetpointExpired, position hold
  void start_move(double now_s, double target_rad, double speed_radps) noexcept;
  void advance_reference(double now_s) noexcept;

  firmware_if::BoardConfig config_;
  firmware_if::CanTransport* port_;
  double period_s_;
  double limit_Nm_;
  double integral_limit_Nm_;  // min(params' limit, limit_Nm_)
  VirtualBoardParams params_;
  firmware_if::ControlMode mode_ = firmware_if::ControlMode::kIdle;
  bool pwm_ = false, running_ = false, silent_ = false;
  std::uint32_t policy_ = 0, fault_word_ = 0;
  double setpoint_Nm_ = 0.0;
  double last_setpoint_s_ = -1.0;
  double ref_rad_ = 0.0;  // position mode's reference
  double ref_rate_radps_ = 0.0;
  double move_from_rad_ = 0.0, move_to_rad_ = 0.0, move_start_s_ = 0.0;
  double move_duration_s_ = 0.0;  // > 0 while a move is under way
  double integral_Nm_ = 0.0;
  double q_last_rad_ = 0.0;
  double position_offset_rad_ = 0.0;
  double position_value_rad_ = std::numeric_limits<double>::quiet_NaN();
  bool status_pending_ = false;
  double last_sporadic_s_ = -1e9;
  std::uint64_t setpoints_ = 0, stored_setpoints_ = 0;
  std::array<firmware_if::CanFrame, 32> rx_{};
};

// A strain (F/T) or inertial board: answers the firmware version, takes a broadcast policy and
// streams its sensor's frames at its rates.
class VirtualSensorBoard {
 public:
  VirtualSensorBoard(const firmware_if::BoardConfig& config, firmware_if::CanTransport& port,
                     double control_rate_hz, const VirtualBoardParams& params);
  void send(double now_s, const sim::FtReading& reading) noexcept;   // a strain board
  void send(double now_s, const sim::ImuReading& reading) noexcept;  // an inertial board
  void receive(double now_s) noexcept;
  void set_silent(bool silent) noexcept { silent_ = silent; }
  // A strain board's spike: the next `frames` force and torque frames carry this much on top of
  // the reading (clamped to the full scale by the encoding), N and N m.
  void inject_ft_spike(const model::Vec3& force_N, const model::Vec3& torque_Nm,
                       int frames = 1) noexcept {
    spike_force_N_ = force_N;
    spike_torque_Nm_ = torque_Nm;
    spike_frames_ = frames;
  }
  const firmware_if::BoardConfig& config() const noexcept { return config_; }

 private:
  // A refused frame is counted in the port's tx_dropped; a board does not retry.
  void send_frame(const firmware_if::CanFrame& f) noexcept { (void)port_->send({&f, 1}); }
  bool due_now(double now_s, double stream_hz) const noexcept;

  firmware_if::BoardConfig config_;
  firmware_if::CanTransport* port_;
  double control_rate_hz_;
  VirtualBoardParams params_;
  std::uint32_t policy_ = 0;
  bool silent_ = false;
  model::Vec3 spike_force_N_ = model::Vec3::Zero(), spike_torque_Nm_ = model::Vec3::Zero();
  int spike_frames_ = 0;
  std::array<firmware_if::CanFrame, 32> rx_{};
};

// Every board of a topology, each a node of its bus with its own transport: ports[k] for the
// k-th board in topology order (bus by bus, board by board; see board_count()).
class VirtualBoardSet {
 public:
  static int board_count(const firmware_if::Topology& topology) noexcept;

  VirtualBoardSet(const firmware_if::Topology& topology,
                  std::span<firmware_if::CanTransport* const> ports,
                  const model::Model& model = model::icub_model(),
                  const VirtualBoardParams& params = {});

  void send(double now_s, const sim::SensorReadings& readings) noexcept;
  void receive(double now_s) noexcept;
  // The joint torques the boards apply (the simulator's torque command), from its state: each
  // board's control step (once per period).
  const model::JointVector& torque_command(const model::JointVector& q_rad,
                                           const model::JointVector& qdot_radps) noexcept;

  VirtualJointBoard& joint_board(int joint) noexcept {
    return joints_[static_cast<std::size_t>(joint_index_[static_cast<std::size_t>(joint)])];
  }
  VirtualSensorBoard& strain_board(model::Foot foot) noexcept {
    return strain_[static_cast<std::size_t>(foot)];
  }
  VirtualSensorBoard& imu_board() noexcept { return imu_.front(); }

 private:
  std::vector<VirtualJointBoard> joints_;
  std::array<int, model::kNumJoints> joint_index_{};
  std::vector<VirtualSensorBoard> strain_;  // indexed by model::Foot (left, right)
  std::vector<VirtualSensorBoard> imu_;
  model::JointVector tau_ = model::JointVector::Zero();
};

}  // namespace icub::hil
