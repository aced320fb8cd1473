// State estimation, step 1 of the control tick (docs/design.md, one tick): the floating base from
// the IMU and legged odometry, filtered joint velocities, CoM and ICP, foot wrenches and CoPs from
// the foot F/T sensors, contact state. Pure computation over model/.
//
// World frame W: z up (against model.gravity_W), origin on the ground (the contact plane, z = 0),
// placed at start by EstimatorConfig's initial_* fields: by default where
// sim::Simulator::reset_standing puts it (x along the left sole, origin midway between the soles).
//
// Method, per tick:
// - Joints: the boards' positions as they come (1 icubdeg encoders need no filter); the boards'
//   velocities through a critically damped second-order low-pass (two identical first-order
//   sections). Chosen over one first-order section because encoder differences put their noise
//   near Nyquist: at the same low-frequency delay the second order attenuates it about 5x more
//   at 500 Hz (40 dB/decade), and unlike a Butterworth it never overshoots a step. Cutoff 20 Hz
//   (delay 9.3 ms): in estimator_test's sway-and-push run with plain encoder differences the RMS
//   ICP error is 1.2 / 0.63 / 0.59 / 0.74 / 1.2 / 2.3 mm at 10 / 20 / 30 / 40 / 60 / 100 Hz (delay
//   below, noise above); 20 Hz leaves room for boards noisier than quantisation.
// - Orientation: R_WI = Rz(-heading_offset) R_EI, R_WB = R_WI R_BI(q)^T with R_BI from the
//   kinematics (imu_frame is on the chest body). A complementary filter in the IMU's earth frame:
//   the gyro (bias removed) propagates R_EI, a correction of gain period /
//   orientation_time_constant_s pulls it to the IMU's orientation (gain 1/n over the first n
//   samples: the running mean while standing still). The IMU's per-sample orientation noise
//   (about 1 mrad) would move the CoM estimate by 0.5 mm through the 0.5 m legs; filtered it is
//   about 15x smaller, and a residual gyro bias b costs only b * orientation_time_constant_s.
// - Heading and gyro bias: during the first gyro_bias_window_s of valid IMU samples (robot assumed
//   standing still) the gyro is averaged into the bias, the heading offset is the circular mean
//   of the offsets that put the initial_heading_foot's sole yaw at initial_yaw_rad (yaw = twist
//   angle about z, defined for any tilt short of upside down), and the anchors are re-initialised
//   every tick from the initial pose; then ready = true and odometry runs.
// - Without the IMU (a sample flagged invalid or rejected, once ready): the fixed-foot
//   assumption. The base orientation is the orientation anchor (its sole's world orientation) of
//   the foot that was primary when the IMU went, held while that foot stays in contact, through
//   the kinematics; the angular velocity from the contact constraint; the complementary filter
//   holds its state. EstimatedState::base_from_feet says so.
// - Base angular velocity: always from the gyro (bias removed), low-passed like the joint
//   velocities, minus the torso joints' contribution from the filtered joint velocities. The gyro
//   measures the chest directly with 2 mrad/s noise and stays right when a foot rocks on an edge;
//   the contact constraint would need the foot flat. Gyro and torso velocities must be delayed
//   alike: with the raw gyro the torso's wobble leaks into the base (estimator_test's motion run:
//   CoM velocity RMS error 4.5 mm/s instead of 2.9), so the whole velocity estimate carries one
//   delay, joint_velocity_delay_s().
// - Base linear velocity: the contact constraint of each foot in contact (sole origin at rest:
//   pdot_WB = -omega_WB x (p_WSole - p_WB) - R_WB pdot_BSole(qdot)), averaged over the feet. With
//   no foot in contact the last one is kept and integrated.
// - Base position: p_WB = anchor - R_WB p_BSole of the primary foot, the foot in contact that
//   carries more (switching when the other carries 20% more). Its anchor (the world position of
//   its sole origin) holds while it stays primary; every other foot in contact is re-anchored each
//   tick where the estimate puts it, and a new primary starts from there: the base never jumps,
//   and a lightly loaded foot that rolls on an edge does not drag it (averaging the two feet's
//   anchors did, by 5.5 mm while the CoM moved over one foot).
// - Feet: contact wrench = F/T reading (child_to_parent, sensor frame) rotated to world minus the
//   weight wrench of the load below the sensor (model::generated::kFtSensors; dynamics of that
//   0.38 kg neglected; control/ft_calibration.hpp's load_weight_wrench, the formula that also
//   predicts a free foot's reading for the offset calibration), moved to the contact point below
//   the sole origin on the contact plane.
//   Contact: normal force above contact_on_N turns on, below contact_off_N turns off.
// - CoM, its velocity (model::centroidal_bias), ICP from the ground projection of the CoM with
//   z0 measured from the contact plane under the feet in contact (last one kept in flight).
// - Inputs: a joint, F/T or IMU sample that is flagged invalid, non-finite or out of range raises
//   its fault bit and its last good value is used instead; a source older than max_stale_s raises
//   kFaultStaleSensor (its value, the newest there is, is still used). Either way the source's
//   consecutive bad ticks are counted (EstimatedState::*_bad_ticks). Outputs are always finite.
//
// Real-time: the constructor validates (std::invalid_argument naming the field) and may
// allocate; reset(), update() and the accessors are noexcept and do not allocate.
#pragma once

#include <array>
#include <cstdint>

#include "control/config_fields.hpp"
#include "control/ft_calibration.hpp"
#include "control/sensor_state.hpp"
#include "model/data.hpp"
#include "model/foot_geometry.hpp"

namespace icub::control {

struct EstimatorConfig {
  double period_s = 0.001;  // tick period, s
  // -3 dB frequency of the joint-velocity low-pass, Hz (< Nyquist). 20 Hz: each section's pole at
  // 31.1 Hz, low-frequency delay 9.3 ms at 1 kHz (Estimator::joint_velocity_delay_s()).
  double joint_velocity_cutoff_hz = 20.0;
  double gyro_bias_window_s = 0.2;  // standing-still averaging at start, s (>= period_s)
  // Complementary filter of the base orientation: time constant of the pull to the IMU, s.
  double orientation_time_constant_s = 0.1;
  // Contact hysteresis on each foot's normal force (foot weight removed), N. Off below the QP's
  // f_min (10 N) so a foot the controller keeps at f_min stays in contact; on 10 N higher, 20x the
  // F/T noise (0.5 N), so noise cannot chatter; both small against the 324 N weight.
  double contact_on_N = 15.0;
  double contact_off_N = 5.0;
  // Placement of W at start: the heading (yaw about z) of initial_heading_foot's sole is
  // initial_yaw_rad, the midpoint of the two sole origins is at initial_xy_m (world x, y, m), the
  // lowest foot-box corner is on z = 0. The defaults reproduce sim::Simulator::reset_standing.
  model::Foot initial_heading_foot = model::Foot::kLeft;
  Eigen::Vector2d initial_xy_m = Eigen::Vector2d::Zero();
  double initial_yaw_rad = 0.0;
  // Base angular velocity while a foot is in contact: from the contact constraint (true) or the
  // gyro (false). The gyro's bias comes from the start-up window, which a robot still settling
  // corrupts; the contact kinematics have no bias.
  bool angular_velocity_from_contacts = false;
  double max_stale_s = 0.02;  // sources older than this raise kFaultStaleSensor, s
  // Joint range check: positions beyond the model's limits by more than this, rad, and speeds
  // above max_joint_speed_radps (iCub's leg motors reach 7.6 rad/s) are invalid.
  double joint_limit_margin_rad = 0.1;
  double max_joint_speed_radps = 20.0;
  double quaternion_norm_tolerance = 0.01;  // | |q| - 1 | above this: invalid IMU sample
  double min_com_height_m = 0.05;           // z0 floor for omega0, m
};

// Cross-field rules (Estimator's constructor): joint_velocity_cutoff_hz below 0.5 / period_s,
// gyro_bias_window_s >= period_s, contact_on_N > contact_off_N.
template <class V>
void visit(V& v, EstimatorConfig& c) {
  using namespace config;
  v.number("period_s", c.period_s, "s, the tick period (the controller's period_s)",
           open_closed(0.0, 1.0));
  v.number("joint_velocity_cutoff_hz", c.joint_velocity_cutoff_hz,
           "Hz, -3 dB frequency of the joint-velocity low-pass (below 0.5 / period_s)",
           open_closed(0.0, 100000.0));
  v.number("gyro_bias_window_s", c.gyro_bias_window_s,
           "s, standing-still averaging of the gyro bias and heading at start (>= period_s)",
           open_closed(0.0, 3600.0));
  v.number("orientation_time_constant_s", c.orientation_time_constant_s,
           "s, the complementary filter's pull of the base orientation to the IMU",
           open_closed(0.0, 3600.0));
  v.number("contact_on_N", c.contact_on_N,
           "N, a foot's normal force above this turns its contact on (> contact_off_N)",
           positive());
  v.number("contact_off_N", c.contact_off_N, "N, below this the contact turns off", positive());
  v.choice("initial_heading_foot", c.initial_heading_foot,
           {{"left", model::Foot::kLeft}, {"right", model::Foot::kRight}},
           "the sole whose heading is initial_yaw_rad at start");
  v.numbers("initial_xy_m", c.initial_xy_m,
            "m, world x, y of the midpoint of the two sole origins at start", finite());
  v.number("initial_yaw_rad", c.initial_yaw_rad, "rad, that sole's heading at start", finite());
  v.flag("angular_velocity_from_contacts", c.angular_velocity_from_contacts,
         "base angular velocity from the contacts (true) or the gyro (false)");
  v.number("max_stale_s", c.max_stale_s, "s, sources older than this are stale",
           open_closed(0.0, 3600.0));
  v.number("joint_limit_margin_rad", c.joint_limit_margin_rad,
           "rad, joint positions beyond the model's limits by more are invalid", non_negative());
  v.number("max_joint_speed_radps", c.max_joint_speed_radps,
           "rad/s, joint speeds above this are invalid", positive());
  v.number("quaternion_norm_tolerance", c.quaternion_norm_tolerance,
           "| |q| - 1 | above this: the IMU sample is invalid", open(0.0, 0.5));
  v.number("min_com_height_m", c.min_com_height_m, "m, z0 floor for omega0", positive());
}

struct FootEstimate {
  // Contact wrench the ground exerts on the foot, world axes, moment about the contact point
  // below the sole origin on the contact plane (N, N m).
  model::Vec3 force_W = model::Vec3::Zero();
  model::Vec3 torque_W = model::Vec3::Zero();
  // Centre of pressure on the contact plane, world, m (valid when in_contact; else the contact
  // point below the sole origin).
  model::Vec3 cop_W = model::Vec3::Zero();
  Eigen::Vector2d cop_sole = Eigen::Vector2d::Zero();  // the same in the sole frame x, y, m
  double normal_force_N = 0.0;                         // along the sole's z, N
  bool in_contact = false;                             // with hysteresis
  // Legged-odometry anchor of the sole origin while in contact, world, m; when not in contact,
  // the sole origin's current estimate (where touchdown will anchor it).
  model::Vec3 anchor_W = model::Vec3::Zero();
};

struct EstimatedState {
  bool ready = false;  // heading aligned and gyro bias estimated
  model::ConfigVector q = model::neutral_configuration();   // [p_WB, quat_WB xyzw, joints measured]
  model::VelocityVector v = model::VelocityVector::Zero();  // mixed; joints filtered
  model::Vec3 p_WCom = model::Vec3::Zero();                 // m, world
  model::Vec3 v_WCom = model::Vec3::Zero();                 // m/s, world
  double com_height_m = 0.0;  // z0: CoM above the contact plane, m (>= min_com_height_m)
  double omega0 = 0.0;        // sqrt(g / z0), 1/s
  Eigen::Vector2d icp_W = Eigen::Vector2d::Zero();  // x_cp = P_G x_com + xd_com / omega0, world xy
  // Global CoP, force-weighted over the feet in contact, world, m; with none in contact, the
  // CoM's projection on the last contact plane.
  model::Vec3 cop_W = model::Vec3::Zero();
  std::array<FootEstimate, 2> feet{};  // index static_cast<int>(model::Foot): left, right
  model::Vec3 gyro_bias_radps = model::Vec3::Zero();  // IMU frame, rad/s
  std::uint32_t faults = 0;  // FaultBit mask of this tick's input problems (not sticky)
  // Consecutive ticks, up to this one, each source has been bad: flagged invalid, rejected by
  // the checks, or older than max_stale_s (0: good this tick). The controller's ride-through
  // (SafetyConfig::max_invalid_input_ticks) counts these.
  std::array<int, model::kNumJoints> joint_bad_ticks{};
  std::array<int, 2> ft_bad_ticks{};  // per foot
  int imu_bad_ticks = 0;
  // This tick's base orientation and angular velocity came from the feet in contact (the IMU
  // sample unusable): the fixed-foot assumption.
  bool base_from_feet = false;
};

class Estimator {
 public:
  // model: kept by reference (must outlive the estimator). Throws std::invalid_argument naming
  // the EstimatorConfig field, or the model's missing foot F/T sensor.
  Estimator(const model::Model& model, const EstimatorConfig& config);

  // Back to the state after construction (not ready, bias window restarted).
  void reset() noexcept;

  // One tick. Fills data with forward_kinematics(q, v), centroidal_map and centroidal_bias at the
  // estimated state (the controller reuses it). noexcept, no heap.
  void update(const SensorState& sensors, model::Data& data) noexcept;

  const EstimatedState& state() const noexcept { return state_; }
  const EstimatorConfig& config() const noexcept { return config_; }
  // Low-frequency delay of the joint-velocity filter, s.
  double joint_velocity_delay_s() const noexcept;

 private:
  void accept_inputs(const SensorState& sensors) noexcept;
  void update_orientation(const Eigen::Quaterniond& q_BI,
                          const Eigen::Quaterniond& q_BHeadingSole) noexcept;
  // Writes EstimatedState::base_from_feet and the holding foot.
  Eigen::Quaterniond base_orientation(const Eigen::Quaterniond& q_BI,
                                      const std::array<model::Se3, 2>& X_BSole) noexcept;
  void initialise_pose(const model::Mat3& R_WB, const std::array<model::Se3, 2>& X_BSole) noexcept;
  void foot_wrenches(const model::Mat3& R_WB, const std::array<model::Se3, 2>& X_BSole,
                     std::array<model::Vec3, 2>& p_BContact, std::array<bool, 2>& was,
                     std::array<bool, 2>& is) noexcept;
  void angular_velocity_from_contacts(const model::Mat3& R_WB,
                                      const std::array<model::Vec3, 2>& omega_BSole_B,
                                      const std::array<bool, 2>& is,
                                      model::Vec3& omega_WB) const noexcept;
  void odometry(const model::Mat3& R_WB, const std::array<model::Se3, 2>& X_BSole,
                const std::array<bool, 2>& was, const std::array<bool, 2>& is) noexcept;
  void linear_velocity_from_contacts(const model::Mat3& R_WB,
                                     const std::array<model::Se3, 2>& X_BSole,
                                     const std::array<model::Vec3, 2>& pdot_BSole,
                                     const std::array<bool, 2>& is,
                                     const model::Vec3& omega_WB) noexcept;
  void contact_plane(const model::Data& data, const model::Mat3& R_WB,
                     const std::array<model::Vec3, 2>& p_BContact,
                     const std::array<bool, 2>& is) noexcept;

  const model::Model& model_;
  EstimatorConfig config_;
  std::array<FtLoad, 2> load_{};
  double velocity_alpha_ = 1.0;    // per-section gain of the joint-velocity filter
  double orientation_gain_ = 1.0;  // complementary filter gain per tick
  int bias_window_ticks_ = 1;

  // Workspace: kinematics with the base at the identity (relative poses and twists).
  model::Data data_B_;

  // Last good inputs.
  bool have_joints_ = false;
  model::JointVector q_joints_ = model::JointVector::Zero();
  model::JointVector qdot_raw_ = model::JointVector::Zero();
  model::JointVector qdot_stage1_ = model::JointVector::Zero();
  model::JointVector qdot_filtered_ = model::JointVector::Zero();
  std::array<model::Vec3, 2> ft_force_S_{}, ft_torque_S_{};
  Eigen::Quaterniond q_EI_ = Eigen::Quaterniond::Identity();
  model::Vec3 gyro_I_ = model::Vec3::Zero();
  bool imu_sample_good_ = false;  // this tick's IMU sample passed the checks

  // Orientation, heading and bias.
  int imu_samples_ = 0;
  model::Vec3 gyro_sum_ = model::Vec3::Zero();
  double heading_cos_sum_ = 0.0, heading_sin_sum_ = 0.0, heading_offset_rad_ = 0.0;
  int filter_ticks_ = 0;                                               // complementary filter
  Eigen::Quaterniond q_EI_filtered_ = Eigen::Quaterniond::Identity();  // its state, in E
  model::Vec3 gyro_stage1_ = model::Vec3::Zero(),
              gyro_filtered_ = model::Vec3::Zero();  // IMU frame
  Eigen::Quaterniond q_WI_ = Eigen::Quaterniond::Identity();

  // Odometry: anchors of the sole origins (world), base position and linear velocity (world),
  // height of the contact plane under the feet last in contact.
  std::array<model::Vec3, 2> anchor_W_{};
  // Orientation anchors of the soles (world), for the base orientation without the IMU.
  std::array<model::Mat3, 2> anchor_R_W_{model::Mat3::Identity(), model::Mat3::Identity()};
  model::Mat3 R_WB_last_ = model::Mat3::Identity();
  int held_by_ = -1;  // the foot whose orientation anchor holds the base without the IMU
  int primary_ = -1;  // the foot whose anchor gives the base position (-1: none yet)
  model::Vec3 p_WB_ = model::Vec3::Zero(), v_WB_ = model::Vec3::Zero();
  double plane_z_ = 0.0;

  EstimatedState state_;
};

}  // namespace icub::control
