#include "sim/sensors.hpp"

#include <cmath>
#include <stdexcept>
#include <string>
#include <string_view>

#include "model/foot_geometry.hpp"

namespace icub::sim {

using model::Vec3;

namespace {

// SplitMix64: decorrelated seeds for the channels' generators from the one configured seed.
std::uint64_t mix_seed(std::uint64_t seed, std::uint64_t channel) noexcept {
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ull * (channel + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

void check_channel(const ChannelNoise& c, const char* field) {
  if (!std::isfinite(c.noise_std) || c.noise_std < 0.0 || !std::isfinite(c.bias) ||
      !std::isfinite(c.quantum) || c.quantum < 0.0) {
    throw std::invalid_argument(std::string("SensorConfig.") + field +
                                ": expected noise_std >= 0, finite bias, quantum >= 0 (0 = none)");
  }
}

model::Se3 to_se3(const model::RawTransform& t) noexcept {
  model::Se3 X;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) X.R(r, c) = t.R[3 * r + c];
    X.p(r) = t.p[r];
  }
  return X;
}

const model::RawFtSensor* find_ft_sensor(std::string_view name) noexcept {
  // Indexed: the generated array holds one dummy entry when there are no sensors.
  for (int i = 0; i < model::generated::kNumFtSensors; ++i) {  // NOLINT(modernize-loop-convert)
    if (name == model::generated::kFtSensors[i].name) return &model::generated::kFtSensors[i];
  }
  return nullptr;
}

}  // namespace

double SensorModel::Channel::draw() noexcept {
  double x = noise.bias;
  if (noise.noise_std > 0.0) x += noise.noise_std * unit(rng);
  return x;
}

double SensorModel::Channel::apply(double truth) noexcept {
  double x = truth + draw();
  if (noise.quantum > 0.0) x = noise.quantum * std::round(x / noise.quantum);
  return x;
}

SensorModel::SensorModel(const model::Model& plant_model, const SensorConfig& config)
    : config_(config) {
  check_channel(config.encoder_rad, "encoder_rad");
  check_channel(config.joint_velocity_radps, "joint_velocity_radps");
  check_channel(config.joint_torque_Nm, "joint_torque_Nm");
  check_channel(config.ft_force_N, "ft_force_N");
  check_channel(config.ft_torque_Nm, "ft_torque_Nm");
  check_channel(config.imu_orientation_rad, "imu_orientation_rad");
  check_channel(config.imu_gyro_radps, "imu_gyro_radps");
  check_channel(config.imu_accel_mps2, "imu_accel_mps2");
  for (const auto* offsets : {&config.ft_force_offset_N, &config.ft_torque_offset_Nm}) {
    for (const std::array<double, 3>& foot : *offsets) {
      for (const double x : foot) {
        if (!std::isfinite(x)) {
          throw std::invalid_argument(
              std::string("SensorConfig.") +
              (offsets == &config.ft_force_offset_N ? "ft_force_offset_N" : "ft_torque_offset_Nm") +
              ": expected finite offsets (N, N m)");
        }
      }
    }
  }
  if (!std::isfinite(config.imu_heading_rad)) {
    throw std::invalid_argument("SensorConfig.imu_heading_rad: expected a finite angle (rad)");
  }

  // Foot F/T sensors: the load below each sensor, in the foot body's A frame.
  const model::Model& nominal = model::icub_model();
  constexpr std::array<const char*, 2> kSensorNames = {"l_foot_ft_sensor", "r_foot_ft_sensor"};
  for (int f = 0; f < 2; ++f) {
    const model::RawFtSensor* raw = find_ft_sensor(kSensorNames[f]);
    if (raw == nullptr) {
      throw std::invalid_argument(std::string("model::generated::kFtSensors: expected the foot "
                                              "F/T sensor ") +
                                  kSensorNames[f] + " (regenerate with the default --ft-sensors)");
    }
    FtSensorGeometry& g = ft_[f];
    g.body = raw->body;
    g.sole_frame = model::index(model::sole_frame(static_cast<model::Foot>(f)));
    if (g.body <= 0 || g.body >= model::kNumBodies ||
        plant_model.frame_body[g.sole_frame] != g.body) {
      throw std::invalid_argument(std::string("model::generated::kFtSensors[") + kSensorNames[f] +
                                  "].body: expected the body of the sole frame");
    }
    const model::Mat3& R_BA = plant_model.R_BA[g.body];
    const model::Se3 X_BS = to_se3(raw->X_BS);
    g.X_AS = {R_BA.transpose() * X_BS.R, R_BA.transpose() * X_BS.p};
    const double* I = raw->I_Com;
    model::Mat3 I_com;
    I_com << I[0], I[1], I[2], I[1], I[3], I[4], I[2], I[4], I[5];
    const model::Inertia load_S = model::Inertia::from_com(
        raw->mass, Vec3(raw->p_SCom[0], raw->p_SCom[1], raw->p_SCom[2]), I_com);
    g.load_A = load_S.expressed_in_parent(g.X_AS);
    const double m_nominal = nominal.inertia[g.body].m;
    const double scale = m_nominal > 0.0 ? plant_model.inertia[g.body].m / m_nominal : 1.0;
    if (!(scale > 0.0) || !std::isfinite(scale)) {
      throw std::invalid_argument("plant model: expected a positive mass for the foot body " +
                                  std::to_string(g.body));
    }
    g.load_A.m *= scale;
    g.load_A.h *= scale;
    g.load_A.I *= scale;
  }

  imu_body_ = plant_model.frame_body[model::index(model::Frame::kImu)];
  X_AI_ = plant_model.X_AF[model::index(model::Frame::kImu)];
  R_EW_ = Eigen::AngleAxisd(config.imu_heading_rad, Vec3::UnitZ()).toRotationMatrix();

  // One stream per channel.
  Channel* channels[] = {&encoder_,   &joint_velocity_,  &joint_torque_, &ft_force_,
                         &ft_torque_, &imu_orientation_, &imu_gyro_,     &imu_accel_};
  const ChannelNoise* settings[] = {&config.encoder_rad,     &config.joint_velocity_radps,
                                    &config.joint_torque_Nm, &config.ft_force_N,
                                    &config.ft_torque_Nm,    &config.imu_orientation_rad,
                                    &config.imu_gyro_radps,  &config.imu_accel_mps2};
  for (std::uint64_t i = 0; i < 8; ++i) {
    channels[i]->noise = *settings[i];
    channels[i]->rng.seed(mix_seed(config.seed, i));
    channels[i]->unit.reset();
  }
}

// The wrench of foot f's F/T sensor, noise-free: see the header for the derivation.
FtReading SensorModel::foot_wrench(const Simulator& sim, int f) const noexcept {
  const FtSensorGeometry& g = ft_[f];
  const model::Data& d = sim.data();
  const model::Motion& v = d.v[g.body];
  const model::Motion& a = d.a[g.body];  // gravity-shifted
  // I_L a' + v x* I_L v: the wrench of the upper part and the contacts on the load.
  model::Force w = g.load_A * a + model::cross(v, g.load_A * v);
  // Minus the contacts at this foot's corners (world forces at points fixed in the sole).
  const model::Mat3& R_WA = d.X_WB[g.body].R;
  const model::Se3& X_AF = sim.model().X_AF[g.sole_frame];
  for (int k = 4 * f; k < 4 * f + 4; ++k) {
    const ContactPoint& c = sim.state().contacts[k];
    if (!c.in_contact) continue;
    const Vec3 r_A = X_AF.act(Simulator::contact_corner(k));
    const Vec3 f_A = R_WA.transpose() * c.force_W;
    w.f -= f_A;
    w.n -= r_A.cross(f_A);
  }
  // w is now the upper part's wrench on the load.
  if (config_.ft_measure_direction == FtMeasureDirection::kChildToParent) {
    w.f = -w.f;
    w.n = -w.n;
  }
  const model::Force w_S = g.X_AS.act_inv(w);
  return {w_S.f, w_S.n};
}

void SensorModel::imu_truth(const Simulator& sim, ImuReading& out,
                            model::Mat3& R_WI) const noexcept {
  const model::Data& d = sim.data();
  const model::Motion& v = d.v[imu_body_];
  const model::Motion& a = d.a[imu_body_];  // gravity-shifted
  const Vec3& r = X_AI_.p;
  const Vec3 v_P = v.v + v.w.cross(r);
  const Vec3 f_A = a.v + a.w.cross(r) + v.w.cross(v_P);  // a_P - g, A coordinates
  const model::Mat3& R_AI = X_AI_.R;
  R_WI = d.X_WB[imu_body_].R * R_AI;
  out.angular_velocity_radps = R_AI.transpose() * v.w;
  out.linear_acceleration_mps2 = R_AI.transpose() * f_A;
  Eigen::Quaterniond quat(R_EW_ * R_WI);
  quat.normalize();
  if (quat.w() < 0.0) quat.coeffs() = -quat.coeffs();
  out.orientation_xyzw = quat.coeffs();  // Eigen stores x, y, z, w
}

void SensorModel::sample(const Simulator& sim, SensorReadings& out) noexcept {
  const SimState& s = sim.state();
  constexpr int kNj = model::kNumJoints;

  // Ground truth.
  truth_.joint_position_rad = s.q.tail<kNj>();
  truth_.joint_velocity_radps = s.v.tail<kNj>();
  truth_.joint_torque_Nm = s.tau_actuator_Nm;
  for (int f = 0; f < 2; ++f) truth_.foot_ft[f] = foot_wrench(sim, f);
  model::Mat3 R_WI;
  imu_truth(sim, truth_.imu, R_WI);

  // Readings: truth + bias + noise, quantised, channel by channel in a fixed order.
  for (int j = 0; j < kNj; ++j)
    out.joint_position_rad[j] = encoder_.apply(truth_.joint_position_rad[j]);
  for (int j = 0; j < kNj; ++j)
    out.joint_velocity_radps[j] = joint_velocity_.apply(truth_.joint_velocity_radps[j]);
  for (int j = 0; j < kNj; ++j)
    out.joint_torque_Nm[j] = joint_torque_.apply(truth_.joint_torque_Nm[j]);
  for (int f = 0; f < 2; ++f) {
    // (truth + 0) + draw is truth + draw bit for bit: zero offsets change nothing.
    const auto u = static_cast<std::size_t>(f);
    for (int i = 0; i < 3; ++i) {
      out.foot_ft[f].force_N[i] = ft_force_.apply(
          truth_.foot_ft[f].force_N[i] + config_.ft_force_offset_N[u][static_cast<std::size_t>(i)]);
    }
    for (int i = 0; i < 3; ++i) {
      out.foot_ft[f].torque_Nm[i] =
          ft_torque_.apply(truth_.foot_ft[f].torque_Nm[i] +
                           config_.ft_torque_offset_Nm[u][static_cast<std::size_t>(i)]);
    }
  }

  // Orientation: R_EI Exp(delta), delta = bias + noise per axis of the IMU frame.
  Vec3 delta;
  for (int i = 0; i < 3; ++i) delta[i] = imu_orientation_.draw();
  const double angle = delta.norm();
  model::Mat3 R_EI = R_EW_ * R_WI;
  if (angle > 0.0) R_EI = R_EI * Eigen::AngleAxisd(angle, delta / angle).toRotationMatrix();
  Eigen::Quaterniond quat(R_EI);
  quat.normalize();
  if (quat.w() < 0.0) quat.coeffs() = -quat.coeffs();
  out.imu.orientation_xyzw = quat.coeffs();
  for (int i = 0; i < 3; ++i) {
    out.imu.angular_velocity_radps[i] = imu_gyro_.apply(truth_.imu.angular_velocity_radps[i]);
  }
  for (int i = 0; i < 3; ++i) {
    out.imu.linear_acceleration_mps2[i] = imu_accel_.apply(truth_.imu.linear_acceleration_mps2[i]);
  }
}

}  // namespace icub::sim
