#include "sim/scenario_dump.hpp"

#include <numbers>

#include "firmware_if/yaml_reader.hpp"
#include "model/generated/icub_model_data.hpp"

namespace icub::sim {
namespace {

// Degrees as the reader's radians divided back (the file's value, within rounding).
constexpr double kDegToRad = std::numbers::pi / 180.0;

// Appends YAML lines at a fixed indentation.
class Lines {
 public:
  explicit Lines(std::string& out) : out_(out) {}
  void key(int indent, const std::string& k) { line(indent, k + ":"); }
  void value(int indent, const std::string& k, const std::string& v) { line(indent, k + ": " + v); }
  void number(int indent, const std::string& k, double x) {
    value(indent, k, yaml::format_number(x));
  }
  void flag(int indent, const std::string& k, bool b) { value(indent, k, b ? "true" : "false"); }
  template <class V>
  void vec(int indent, const std::string& k, const V& v, double scale = 1.0) {
    std::string s = "[";
    for (int i = 0; i < static_cast<int>(v.size()); ++i) {
      s += (i > 0 ? ", " : "") + yaml::format_number(scale * v[i]);
    }
    value(indent, k, s + "]");
  }

 private:
  void line(int indent, const std::string& text) {
    out_.append(static_cast<std::size_t>(indent), ' ');
    out_ += text;
    out_ += '\n';
  }
  std::string& out_;
};

void sim_section(Lines& l, const SimConfig& c) {
  l.key(0, "sim");
  l.number(2, "period_s", c.period_s);
  l.number(2, "substeps", c.substeps);
  l.flag(2, "gravity", c.gravity);
  l.flag(2, "contact_enabled", c.contact_enabled);
  l.key(2, "contact");
  l.number(4, "normal_stiffness_Npm", c.contact.normal_stiffness_Npm);
  l.number(4, "normal_damping_Nspm", c.contact.normal_damping_Nspm);
  l.number(4, "tangential_stiffness_Npm", c.contact.tangential_stiffness_Npm);
  l.number(4, "tangential_damping_Nspm", c.contact.tangential_damping_Nspm);
  l.number(4, "friction_coefficient", c.contact.friction_coefficient);
  l.key(2, "joints");
  l.flag(4, "damping_from_urdf", c.joints.damping_from_urdf);
  l.number(4, "damping_Nmsprad", c.joints.damping_Nmsprad);
  l.number(4, "coulomb_Nm", c.joints.coulomb_Nm);
  l.number(4, "coulomb_width_radps", c.joints.coulomb_width_radps);
  l.number(4, "stop_stiffness_Nmprad", c.joints.stop_stiffness_Nmprad);
  l.number(4, "stop_damping_Nmsprad", c.joints.stop_damping_Nmsprad);
  l.number(4, "actuator_time_constant_s", c.joints.actuator_time_constant_s);
  l.flag(4, "velocity_limits", c.joints.velocity_limits);
  l.number(4, "velocity_limit_damping_Nmsprad", c.joints.velocity_limit_damping_Nmsprad);
}

void sensors_section(Lines& l, const SensorConfig& s) {
  l.key(0, "sensors");
  l.value(2, "seed", std::to_string(s.seed));
  l.value(2, "ft_measure_direction",
          s.ft_measure_direction == FtMeasureDirection::kChildToParent ? "child_to_parent"
                                                                       : "parent_to_child");
  l.number(2, "imu_heading_deg", s.imu_heading_rad / kDegToRad);
  const std::pair<const char*, const ChannelNoise*> channels[] = {
      {"encoder_rad", &s.encoder_rad},         {"joint_velocity_radps", &s.joint_velocity_radps},
      {"joint_torque_Nm", &s.joint_torque_Nm}, {"ft_force_N", &s.ft_force_N},
      {"ft_torque_Nm", &s.ft_torque_Nm},       {"imu_orientation_rad", &s.imu_orientation_rad},
      {"imu_gyro_radps", &s.imu_gyro_radps},   {"imu_accel_mps2", &s.imu_accel_mps2}};
  for (const auto& [key, c] : channels) {
    l.key(2, key);
    l.number(4, "noise_std", c->noise_std);
    l.number(4, "bias", c->bias);
    l.number(4, "quantum", c->quantum);
  }
}

void mismatch_section(Lines& l, const ModelMismatch& m) {
  l.key(0, "mismatch");
  l.flag(2, "realistic_placeholders", m.realistic_placeholders);
  l.key(2, "bodies");
  for (int b = 0; b < model::kNumBodies; ++b) {
    l.key(4, model::generated::kBodies[b].name);
    l.number(6, "mass_scale", m.mass_scale[static_cast<std::size_t>(b)]);
    l.number(6, "inertia_scale", m.inertia_scale[static_cast<std::size_t>(b)]);
  }
}

void fall_section(Lines& l, const FallThresholds& f) {
  l.key(0, "fall");
  l.number(2, "min_base_height_m", f.min_base_height_m);
  l.number(2, "max_tilt_deg", f.max_tilt_deg);
  l.number(2, "touch_margin_m", f.touch_margin_m);
}

const char* gravity_compensation_name(GravityCompensation g) {
  switch (g) {
    case GravityCompensation::kLive:
      return "live";
    case GravityCompensation::kFrozen:
      return "frozen";
    case GravityCompensation::kOff:
      return "off";
  }
  return "?";
}

}  // namespace

std::string plant_sections_yaml(const Scenario& s) {
  std::string out;
  Lines l(out);
  sim_section(l, s.sim);
  sensors_section(l, s.sensors);
  mismatch_section(l, s.mismatch);
  fall_section(l, s.fall);
  return out;
}

std::string scenario_yaml(const Scenario& s) {
  std::string out;
  Lines l(out);
  l.value(0, "description", yaml::quoted(s.description));
  l.number(0, "duration_s", s.duration_s);
  l.key(0, "initial");
  l.key(2, "joints_deg");
  for (int j = 0; j < model::kNumJoints; ++j) {
    l.number(4, model::kJointNames[j], s.initial.q_joints_rad[j] / kDegToRad);
  }
  l.flag(2, "standing", s.initial.standing);
  l.flag(2, "settled", s.initial.settled);
  l.number(2, "drop_height_m", s.initial.drop_height_m);
  if (!s.initial.standing) {  // standing places the base itself
    l.vec(2, "base_position_m", s.initial.base_position_m);
    l.vec(2, "base_rpy_deg", s.initial.base_rpy_rad, 1.0 / kDegToRad);
  }
  l.key(0, "posture_hold");
  l.number(2, "kp_Nmprad", s.hold.gains.kp_Nmprad);
  l.number(2, "kd_Nmsprad", s.hold.gains.kd_Nmsprad);
  l.value(2, "gravity_compensation", gravity_compensation_name(s.hold.gravity_compensation));
  if (s.pushes.empty()) {
    l.value(0, "pushes", "[]");
  } else {
    l.key(0, "pushes");
  }
  for (const ScenarioPush& p : s.pushes) {
    l.value(2, "- link", yaml::quoted(p.link.empty() ? "chest" : p.link));
    l.vec(4, "point_m", p.point_m);
    l.vec(4, "direction", p.push.direction_W);
    l.number(4, "force_N", p.push.force_N);
    l.number(4, "start_s", p.push.start_s);
    l.number(4, "duration_s", p.push.duration_s);
  }
  out += plant_sections_yaml(s);
  return out;
}

}  // namespace icub::sim
