#include "sim/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string_view>

#include <yaml-cpp/yaml.h>

#include "firmware_if/yaml_reader.hpp"
#include "model/centroidal.hpp"
#include "model/crba.hpp"
#include "model/foot_geometry.hpp"
#include "model/kinematics.hpp"

namespace icub::sim {

namespace {

using yaml::join;
using yaml::optional;
using yaml::Reader;

constexpr double kDegToRad = std::numbers::pi / 180.0;

// ---------------------------------------------------------------------------------------------
// Sections.

void read_contact(const Reader& r, const YAML::Node& n, const std::string& path, ContactParams& c) {
  r.check_map(n, path,
              {"normal_stiffness_Npm", "normal_damping_Nspm", "tangential_stiffness_Npm",
               "tangential_damping_Nspm", "friction_coefficient"});
  auto p = [&](const char* k) { return Reader::child(path, k); };
  optional(n, "normal_stiffness_Npm", [&](auto& x) {
    c.normal_stiffness_Npm = r.positive(x, p("normal_stiffness_Npm"), 1e9, "N/m");
  });
  optional(n, "normal_damping_Nspm", [&](auto& x) {
    c.normal_damping_Nspm = r.non_negative(x, p("normal_damping_Nspm"), 1e7, "N s/m");
  });
  optional(n, "tangential_stiffness_Npm", [&](auto& x) {
    c.tangential_stiffness_Npm = r.positive(x, p("tangential_stiffness_Npm"), 1e9, "N/m");
  });
  optional(n, "tangential_damping_Nspm", [&](auto& x) {
    c.tangential_damping_Nspm = r.non_negative(x, p("tangential_damping_Nspm"), 1e7, "N s/m");
  });
  optional(n, "friction_coefficient", [&](auto& x) {
    c.friction_coefficient = r.non_negative(x, p("friction_coefficient"), 10.0);
  });
}

void read_joints(const Reader& r, const YAML::Node& n, const std::string& path, JointParams& j) {
  r.check_map(n, path,
              {"damping_from_urdf", "damping_Nmsprad", "coulomb_Nm", "coulomb_width_radps",
               "stop_stiffness_Nmprad", "stop_damping_Nmsprad", "actuator_time_constant_s",
               "velocity_limits", "velocity_limit_damping_Nmsprad"});
  auto p = [&](const char* k) { return Reader::child(path, k); };
  optional(n, "damping_from_urdf",
           [&](auto& x) { j.damping_from_urdf = r.boolean(x, p("damping_from_urdf")); });
  optional(n, "damping_Nmsprad", [&](auto& x) {
    j.damping_Nmsprad = r.non_negative(x, p("damping_Nmsprad"), 1e3, "N m s/rad");
  });
  optional(n, "coulomb_Nm",
           [&](auto& x) { j.coulomb_Nm = r.non_negative(x, p("coulomb_Nm"), 1e3, "N m"); });
  optional(n, "coulomb_width_radps", [&](auto& x) {
    j.coulomb_width_radps = r.positive(x, p("coulomb_width_radps"), 1e3, "rad/s");
  });
  optional(n, "stop_stiffness_Nmprad", [&](auto& x) {
    j.stop_stiffness_Nmprad = r.non_negative(x, p("stop_stiffness_Nmprad"), 1e7, "N m/rad");
  });
  optional(n, "stop_damping_Nmsprad", [&](auto& x) {
    j.stop_damping_Nmsprad = r.non_negative(x, p("stop_damping_Nmsprad"), 1e5, "N m s/rad");
  });
  optional(n, "actuator_time_constant_s", [&](auto& x) {
    j.actuator_time_constant_s = r.non_negative(x, p("actuator_time_constant_s"), 1.0, "s");
  });
  optional(n, "velocity_limits",
           [&](auto& x) { j.velocity_limits = r.boolean(x, p("velocity_limits")); });
  optional(n, "velocity_limit_damping_Nmsprad", [&](auto& x) {
    j.velocity_limit_damping_Nmsprad =
        r.non_negative(x, p("velocity_limit_damping_Nmsprad"), 1e5, "N m s/rad");
  });
}

void read_sim(const Reader& r, const YAML::Node& n, SimConfig& s) {
  const std::string path = "sim";
  r.check_map(n, path, {"period_s", "substeps", "gravity", "contact_enabled", "contact", "joints"});
  optional(n, "period_s",
           [&](auto& x) { s.period_s = r.number(x, "sim.period_s", 1e-4, 0.1, "s"); });
  optional(n, "substeps", [&](auto& x) { s.substeps = r.integer_in(x, "sim.substeps", 1, 1000); });
  optional(n, "gravity", [&](auto& x) { s.gravity = r.boolean(x, "sim.gravity"); });
  optional(n, "contact_enabled",
           [&](auto& x) { s.contact_enabled = r.boolean(x, "sim.contact_enabled"); });
  optional(n, "contact", [&](auto& x) { read_contact(r, x, "sim.contact", s.contact); });
  optional(n, "joints", [&](auto& x) { read_joints(r, x, "sim.joints", s.joints); });
}

std::string joint_list() {
  std::string s;
  for (int j = 0; j < model::kNumJoints; ++j)
    s += (j ? ", " : "") + std::string(model::kJointNames[j]);
  return s;
}

void read_initial(const Reader& r, const YAML::Node& n, const model::Model& nominal,
                  InitialState& init) {
  r.check_map(
      n, "initial",
      {"joints_deg", "standing", "settled", "drop_height_m", "base_position_m", "base_rpy_deg"});
  optional(n, "joints_deg", [&](const YAML::Node& joints) {
    if (!joints.IsMap())
      r.fail(joints, "initial.joints_deg", Reader::describe(joints), "a map of joint name -> deg");
    for (const auto& kv : joints) {
      const std::string name = kv.first.IsScalar() ? kv.first.Scalar() : Reader::describe(kv.first);
      const std::string path = "initial.joints_deg." + name;
      const int j = model::joint_index(name);
      if (j < 0)
        r.fail(kv.first, path, "unknown joint '" + name + "'",
               "one of the controlled joints: " + joint_list());
      const double deg = r.number(kv.second, path, -360.0, 360.0, "deg");
      const double lo = nominal.q_lower_rad[j] / kDegToRad, hi = nominal.q_upper_rad[j] / kDegToRad;
      if (deg < lo || deg > hi) {
        std::ostringstream e;
        e << "a value within the joint's limits [" << lo << ", " << hi << "] deg";
        r.fail(kv.second, path, Reader::describe(kv.second), e.str());
      }
      init.q_joints_rad[j] = deg * kDegToRad;
    }
  });
  optional(n, "standing", [&](auto& x) { init.standing = r.boolean(x, "initial.standing"); });
  optional(n, "drop_height_m", [&](auto& x) {
    init.drop_height_m = r.non_negative(x, "initial.drop_height_m", 1.0, "m");
  });
  const YAML::Node settled = n["settled"];
  if (settled.IsDefined()) {
    init.settled = r.boolean(settled, "initial.settled");
    if (init.settled && init.drop_height_m > 0.0) {
      r.fail(settled, "initial.settled", "'true' with drop_height_m > 0",
             "settled only for a robot starting on the ground (drop_height_m: 0)");
    }
  }
  if (init.drop_height_m > 0.0) init.settled = false;
  for (const char* key : {"base_position_m", "base_rpy_deg"}) {
    const YAML::Node x = n[key];
    if (!x.IsDefined()) continue;
    if (init.standing) {
      r.fail(x, std::string("initial.") + key, "a base pose with standing: true",
             "standing: false for an explicit base pose (standing places the feet on the ground)");
    }
    const model::Vec3 v = r.vec3(x, std::string("initial.") + key, 360.0);
    if (std::string_view(key) == "base_position_m") {
      init.base_position_m = v;
    } else {
      init.base_rpy_rad = v * kDegToRad;
    }
  }
}

void read_hold(const Reader& r, const YAML::Node& n, PostureHoldSettings& h) {
  r.check_map(n, "posture_hold", {"kp_Nmprad", "kd_Nmsprad", "gravity_compensation"});
  optional(n, "kp_Nmprad", [&](auto& x) {
    h.gains.kp_Nmprad = r.non_negative(x, "posture_hold.kp_Nmprad", 1e5, "N m/rad");
  });
  optional(n, "kd_Nmsprad", [&](auto& x) {
    h.gains.kd_Nmsprad = r.non_negative(x, "posture_hold.kd_Nmsprad", 1e4, "N m s/rad");
  });
  optional(n, "gravity_compensation", [&](const YAML::Node& x) {
    const char* expected = "one of live, frozen, off";
    const std::string s = x.IsScalar() ? x.Scalar() : "";
    if (s == "live") {
      h.gravity_compensation = GravityCompensation::kLive;
    } else if (s == "frozen") {
      h.gravity_compensation = GravityCompensation::kFrozen;
    } else if (s == "off") {
      h.gravity_compensation = GravityCompensation::kOff;
    } else {
      r.fail(x, "posture_hold.gravity_compensation", Reader::describe(x), expected);
    }
  });
}

std::string link_list() {
  std::string s = "a body (";
  for (int b = 0; b < model::kNumBodies; ++b)
    s += (b ? ", " : "") + std::string(model::generated::kBodies[b].name);
  s += ") or a frame of interest (";
  for (int f = 0; f < model::kNumFrames; ++f)
    s += (f ? ", " : "") + std::string(model::kFrameNames[f]);
  return s + ")";
}

ScenarioPush read_push(const Reader& r, const YAML::Node& n, const std::string& path,
                       const model::Model& nominal) {
  r.check_map(n, path,
              {"link", "point_m", "direction", "force_N", "impulse_Ns", "start_s", "duration_s"});
  auto p = [&](const char* k) { return Reader::child(path, k); };
  ScenarioPush sp;
  sp.link = "chest";
  model::Vec3 point = model::Vec3::Zero();
  optional(n, "link", [&](auto& x) { sp.link = r.text(x, p("link")); });
  optional(n, "point_m", [&](auto& x) { point = r.vec3(x, p("point_m"), 10.0); });

  // Link: a body (point in its URDF frame) or a frame of interest (point in that frame).
  sp.point_m = point;
  int body = -1;
  for (int b = 0; b < model::kNumBodies; ++b) {
    if (sp.link == model::generated::kBodies[b].name) body = b;
  }
  if (body >= 0) {
    sp.push.body = body;
    sp.push.p_BPoint = point;
  } else {
    int frame = -1;
    for (int f = 0; f < model::kNumFrames; ++f) {
      if (sp.link == model::kFrameNames[f]) frame = f;
    }
    if (frame < 0) {
      const YAML::Node where = n["link"];
      r.fail(where.IsDefined() ? where : n, p("link"), "unknown link '" + sp.link + "'",
             link_list());
    }
    sp.push.body = nominal.frame_body[frame];
    // Frame -> A frame of its body -> URDF body frame.
    sp.push.p_BPoint = nominal.R_BA[sp.push.body] * nominal.X_AF[frame].act(point);
  }

  const YAML::Node dir = n["direction"];
  if (!dir.IsDefined())
    r.fail(n, p("direction"), "no direction", "a list of 3 numbers (world frame)");
  const model::Vec3 d = r.vec3(dir, p("direction"), 1e3);
  const double norm = d.norm();
  if (!(norm > 0.0) || !std::isfinite(norm)) {
    r.fail(dir, p("direction"), Reader::describe(dir), "a non-zero direction (world frame)");
  }
  sp.push.direction_W = d / norm;

  const YAML::Node start = n["start_s"];
  if (!start.IsDefined()) r.fail(n, p("start_s"), "no start_s", "the push's start time, s >= 0");
  sp.push.start_s = r.non_negative(start, p("start_s"), 3600.0, "s");
  optional(n, "duration_s",
           [&](auto& x) { sp.push.duration_s = r.positive(x, p("duration_s"), 10.0, "s"); });

  const YAML::Node force = n["force_N"], impulse = n["impulse_Ns"];
  if (force.IsDefined() == impulse.IsDefined()) {
    r.fail(n, path,
           force.IsDefined() ? "both force_N and impulse_Ns" : "neither force_N nor impulse_Ns",
           "exactly one of force_N (with duration_s) or impulse_Ns (with duration_s)");
  }
  if (force.IsDefined()) {
    sp.push.force_N = r.non_negative(force, p("force_N"), 1e4, "N");
  } else {
    sp.push.force_N = r.non_negative(impulse, p("impulse_Ns"), 1e3, "N s") / sp.push.duration_s;
    if (!std::isfinite(sp.push.force_N)) {  // a huge impulse over a tiny duration
      r.fail(impulse, p("impulse_Ns"), Reader::describe(impulse),
             "an impulse whose force over duration_s is finite");
    }
  }
  return sp;
}

void read_channel(const Reader& r, const YAML::Node& n, const std::string& path, ChannelNoise& c) {
  r.check_map(n, path, {"noise_std", "bias", "quantum"});
  optional(n, "noise_std", [&](auto& x) {
    c.noise_std = r.non_negative(x, Reader::child(path, "noise_std"), 1e3);
  });
  optional(n, "bias",
           [&](auto& x) { c.bias = r.number(x, Reader::child(path, "bias"), -1e3, 1e3); });
  optional(n, "quantum",
           [&](auto& x) { c.quantum = r.non_negative(x, Reader::child(path, "quantum"), 1e3); });
}

void read_sensors(const Reader& r, const YAML::Node& n, SensorConfig& s) {
  r.check_map(n, "sensors",
              {"seed", "encoder_rad", "joint_velocity_radps", "joint_torque_Nm", "ft_force_N",
               "ft_torque_Nm", "ft_measure_direction", "imu_orientation_rad", "imu_gyro_radps",
               "imu_accel_mps2", "imu_heading_deg"});
  optional(n, "seed", [&](auto& x) { s.seed = r.unsigned_integer(x, "sensors.seed"); });
  const std::pair<const char*, ChannelNoise*> channels[] = {
      {"encoder_rad", &s.encoder_rad},         {"joint_velocity_radps", &s.joint_velocity_radps},
      {"joint_torque_Nm", &s.joint_torque_Nm}, {"ft_force_N", &s.ft_force_N},
      {"ft_torque_Nm", &s.ft_torque_Nm},       {"imu_orientation_rad", &s.imu_orientation_rad},
      {"imu_gyro_radps", &s.imu_gyro_radps},   {"imu_accel_mps2", &s.imu_accel_mps2}};
  for (const auto& entry : channels) {
    const char* key = entry.first;
    ChannelNoise* channel = entry.second;
    optional(n, key, [&](auto& x) { read_channel(r, x, std::string("sensors.") + key, *channel); });
  }
  optional(n, "ft_measure_direction", [&](const YAML::Node& x) {
    const std::string v = x.IsScalar() ? x.Scalar() : "";
    if (v == "child_to_parent") {
      s.ft_measure_direction = FtMeasureDirection::kChildToParent;
    } else if (v == "parent_to_child") {
      s.ft_measure_direction = FtMeasureDirection::kParentToChild;
    } else {
      r.fail(x, "sensors.ft_measure_direction", Reader::describe(x),
             "child_to_parent or parent_to_child");
    }
  });
  optional(n, "imu_heading_deg", [&](auto& x) {
    s.imu_heading_rad = r.number(x, "sensors.imu_heading_deg", -360.0, 360.0, "deg") * kDegToRad;
  });
}

void read_scales(const Reader& r, const YAML::Node& n, const std::string& path, double& mass,
                 double& inertia) {
  r.check_map(n, path, {"mass_scale", "inertia_scale"});
  optional(n, "mass_scale",
           [&](auto& x) { mass = r.number(x, Reader::child(path, "mass_scale"), 0.01, 100.0); });
  optional(n, "inertia_scale", [&](auto& x) {
    inertia = r.number(x, Reader::child(path, "inertia_scale"), 0.01, 100.0);
  });
}

void read_mismatch(const Reader& r, const YAML::Node& n, ModelMismatch& m) {
  r.check_map(n, "mismatch", {"realistic_placeholders", "all", "bodies"});
  optional(n, "realistic_placeholders", [&](auto& x) {
    m.realistic_placeholders = r.boolean(x, "mismatch.realistic_placeholders");
  });
  optional(n, "all", [&](const YAML::Node& x) {
    double ms = 1.0, is = 1.0;
    read_scales(r, x, "mismatch.all", ms, is);
    m.mass_scale.fill(ms);
    m.inertia_scale.fill(is);
  });
  optional(n, "bodies", [&](const YAML::Node& bodies) {
    if (!bodies.IsMap())
      r.fail(bodies, "mismatch.bodies", Reader::describe(bodies),
             "a map of body name -> {mass_scale, inertia_scale}");
    for (const auto& kv : bodies) {
      const std::string name = kv.first.IsScalar() ? kv.first.Scalar() : Reader::describe(kv.first);
      const std::string path = "mismatch.bodies." + name;
      int body = -1;
      for (int b = 0; b < model::kNumBodies; ++b) {
        if (name == model::generated::kBodies[b].name) body = b;
      }
      if (body < 0) {
        std::string list;
        for (int b = 0; b < model::kNumBodies; ++b)
          list += (b ? ", " : "") + std::string(model::generated::kBodies[b].name);
        r.fail(kv.first, path, "unknown body '" + name + "'", "one of the model's bodies: " + list);
      }
      read_scales(r, kv.second, path, m.mass_scale[body], m.inertia_scale[body]);
    }
  });
}

void read_fall(const Reader& r, const YAML::Node& n, FallThresholds& f) {
  r.check_map(n, "fall", {"min_base_height_m", "max_tilt_deg", "touch_margin_m"});
  optional(n, "min_base_height_m", [&](auto& x) {
    f.min_base_height_m = r.number(x, "fall.min_base_height_m", 0.0, 2.0, "m");
  });
  optional(n, "max_tilt_deg", [&](const YAML::Node& x) {
    f.max_tilt_deg = r.positive(x, "fall.max_tilt_deg", 180.0, "deg");
    if (f.max_tilt_deg > 180.0)
      r.fail(x, "fall.max_tilt_deg", Reader::describe(x), "an angle in (0, 180] deg");
  });
  optional(n, "touch_margin_m",
           [&](auto& x) { f.touch_margin_m = r.non_negative(x, "fall.touch_margin_m", 1.0, "m"); });
}

// Every push is applied whole: at least one physics sub-step long (the sub-step averages the force
// over its overlap with the push: a shorter push would be a sub-step's mean, not the push) and
// over before the run's end.
void check_pushes_apply(const Reader& r, const YAML::Node& root, const Scenario& s) {
  const double dt = s.sim.period_s / s.sim.substeps;
  for (std::size_t i = 0; i < s.pushes.size(); ++i) {
    const Push& p = s.pushes[i].push;
    const YAML::Node n = root["pushes"][i];
    const std::string path = "pushes[" + std::to_string(i) + "]";
    if (p.duration_s < dt) {
      const YAML::Node d = n["duration_s"].IsDefined() ? n["duration_s"] : n;
      r.fail(d, path + ".duration_s", yaml::format_number(p.duration_s) + " s",
             "at least one physics sub-step, sim.period_s / sim.substeps = " +
                 yaml::format_number(dt) + " s");
    }
    if (p.start_s + p.duration_s > s.duration_s) {
      r.fail(
          n["start_s"], path + ".start_s",
          "a push to " + yaml::format_number(p.start_s + p.duration_s) + " s",
          "a push over by the run's end, duration_s = " + yaml::format_number(s.duration_s) + " s");
    }
  }
}

Scenario parse_root(const Reader& r, const YAML::Node& root, const std::string& source,
                    const std::vector<std::string>& foreign_sections) {
  Scenario s;
  s.source = source;
  if (root.IsNull()) return s;  // an empty file: all defaults
  std::vector<std::string> known = {"description", "duration_s",   "sim",
                                    "initial",     "posture_hold", "pushes",
                                    "sensors",     "mismatch",     "fall"};
  known.insert(known.end(), foreign_sections.begin(), foreign_sections.end());
  r.check_map(root, "", known);
  const model::Model& nominal = model::icub_model();
  optional(root, "description", [&](auto& x) { s.description = r.text(x, "description"); });
  optional(root, "duration_s",
           [&](auto& x) { s.duration_s = r.positive(x, "duration_s", 3600.0, "s"); });
  optional(root, "sim", [&](auto& x) { read_sim(r, x, s.sim); });
  optional(root, "initial", [&](auto& x) { read_initial(r, x, nominal, s.initial); });
  optional(root, "posture_hold", [&](auto& x) { read_hold(r, x, s.hold); });
  optional(root, "pushes", [&](const YAML::Node& list) {
    if (!list.IsSequence()) r.fail(list, "pushes", Reader::describe(list), "a list of pushes");
    if (list.size() > static_cast<std::size_t>(kMaxPushes)) {
      r.fail(list, "pushes", "a list of " + std::to_string(list.size()) + " pushes",
             "at most " + std::to_string(kMaxPushes) + " (sim::kMaxPushes)");
    }
    for (std::size_t i = 0; i < list.size(); ++i) {
      s.pushes.push_back(read_push(r, list[i], "pushes[" + std::to_string(i) + "]", nominal));
    }
  });
  optional(root, "sensors", [&](auto& x) { read_sensors(r, x, s.sensors); });
  optional(root, "mismatch", [&](auto& x) { read_mismatch(r, x, s.mismatch); });
  optional(root, "fall", [&](auto& x) { read_fall(r, x, s.fall); });
  check_pushes_apply(r, root, s);
  return s;
}

// ---------------------------------------------------------------------------------------------
// Standing equilibrium on the corner springs.

// Vertical force and the two tipping moments about the CoM of the corner springs, minus the
// weight: zero at the static equilibrium.
Eigen::Vector3d balance_residual(const model::Model& m, const SimConfig& config,
                                 const model::ConfigVector& q, model::Data& d) {
  model::forward_kinematics(m, d, q);
  model::center_of_mass(m, d);
  Eigen::Vector3d r(m.total_mass_kg * m.gravity_W.z(), 0.0, 0.0);
  for (int k = 0; k < kNumContacts; ++k) {
    const model::Vec3 p = model::frame_pose(d, model::sole_frame(static_cast<model::Foot>(k / 4)))
                              .act(Simulator::contact_corner(k));
    const double fz = config.contact.normal_stiffness_Npm * std::max(0.0, -p.z());
    r[0] += fz;
    r[1] += (p.y() - d.p_WCom.y()) * fz;  // moment about world x
    r[2] -= (p.x() - d.p_WCom.x()) * fz;  // moment about world y
  }
  return r;
}

// q moved rigidly: down by u[0], rotated by (u[1], u[2]) about world x, y through pivot c.
model::ConfigVector move_rigidly(const model::ConfigVector& q0, const Eigen::Vector3d& u,
                                 const model::Vec3& c) {
  model::ConfigVector q = q0;
  const Eigen::Quaterniond quat(q0[6], q0[3], q0[4], q0[5]);
  const model::Vec3 w(u[1], u[2], 0.0);
  const double angle = w.norm();
  const model::Mat3 R =
      angle > 0.0 ? model::Mat3(Eigen::AngleAxisd(angle, w / angle)) : model::Mat3::Identity();
  model::Vec3 p = R * (q0.head<3>() - c) + c;
  p.z() -= u[0];
  Eigen::Quaterniond next(R * quat.toRotationMatrix());
  next.normalize();
  q.head<3>() = p;
  q.segment<4>(3) << next.x(), next.y(), next.z(), next.w();
  return q;
}

}  // namespace

// ---------------------------------------------------------------------------------------------

Scenario parse_scenario(const std::string& yaml_text, const std::string& source,
                        const std::vector<std::string>& foreign_sections) {
  const Reader r(source);
  return parse_root(r, yaml::load_document(yaml_text, source), source, foreign_sections);
}

Scenario load_scenario(const std::string& path) {
  return parse_scenario(yaml::read_text_file(path, "scenario file (YAML, sim/scenario.hpp)"), path);
}

model::ConfigVector settled_standing_configuration(const model::Model& plant,
                                                   const SimConfig& config,
                                                   const model::JointVector& q_joints) {
  Simulator sim(plant, config);
  sim.reset_standing(q_joints);
  const model::ConfigVector q_touch = sim.state().q;
  const model::Model& m = sim.model();  // gravity zeroed when config.gravity is off
  const double weight = -m.total_mass_kg * m.gravity_W.z();
  if (!config.contact_enabled || !(weight > 0.0)) return q_touch;

  model::Data d;
  model::forward_kinematics(m, d, q_touch);
  model::center_of_mass(m, d);
  const model::Vec3 pivot = d.p_WCom;
  // Newton on (sink, roll, pitch), from the mean static compression.
  Eigen::Vector3d u(weight / (kNumContacts * config.contact.normal_stiffness_Npm), 0.0, 0.0);
  for (int it = 0; it < 30; ++it) {
    const Eigen::Vector3d r = balance_residual(m, config, move_rigidly(q_touch, u, pivot), d);
    if (r.norm() < 1e-9 * weight) return move_rigidly(q_touch, u, pivot);
    Eigen::Matrix3d J;
    for (int i = 0; i < 3; ++i) {
      Eigen::Vector3d du = Eigen::Vector3d::Zero();
      du[i] = 1e-8;
      J.col(i) = (balance_residual(m, config, move_rigidly(q_touch, u + du, pivot), d) - r) / du[i];
    }
    const Eigen::Vector3d step = J.fullPivLu().solve(r);
    if (!step.allFinite()) break;
    u -= step;
  }
  return q_touch;
}

model::ConfigVector initial_configuration(const Scenario& scenario, const model::Model& plant) {
  const InitialState& init = scenario.initial;
  model::ConfigVector q = model::neutral_configuration();
  if (init.standing) {
    if (init.settled) {
      q = settled_standing_configuration(plant, scenario.sim, init.q_joints_rad);
    } else {
      Simulator sim(plant, scenario.sim);
      sim.reset_standing(init.q_joints_rad);
      q = sim.state().q;
    }
  } else {
    const model::Vec3& rpy = init.base_rpy_rad;
    const Eigen::Quaterniond quat(Eigen::AngleAxisd(rpy.z(), model::Vec3::UnitZ()) *
                                  Eigen::AngleAxisd(rpy.y(), model::Vec3::UnitY()) *
                                  Eigen::AngleAxisd(rpy.x(), model::Vec3::UnitX()));
    q.head<3>() = init.base_position_m;
    q.segment<4>(3) << quat.x(), quat.y(), quat.z(), quat.w();
    q.tail<model::kNumJoints>() = init.q_joints_rad;
  }
  q[2] += init.drop_height_m;
  return q;
}

// ---------------------------------------------------------------------------------------------
// ScenarioRunner

ScenarioRunner::ScenarioRunner(const Scenario& scenario, const model::Model& nominal)
    : scenario_(scenario),
      sim_(perturbed_model(nominal, scenario.mismatch), scenario.sim),
      hold_(nominal, scenario.initial.q_joints_rad, scenario.hold.gains) {
  sim_.reset(initial_configuration(scenario_, sim_.model()), model::VelocityVector::Zero());
  for (const ScenarioPush& p : scenario_.pushes) {
    if (!sim_.add_push(p.push))
      throw std::runtime_error(scenario_.source + ": pushes: too many pushes");
  }
  // The gravity compensation at the initial state (the frozen mode's constant torque).
  hold_.update(sim_.state().q, sim_.state().v);
  tau_g0_ = hold_.gravity_torques();
  update_kinematics();
}

void ScenarioRunner::update_kinematics() noexcept {
  const SimState& st = sim_.state();
  model::forward_kinematics(sim_.model(), data_, st.q, st.v);
  model::centroidal_bias(sim_.model(), data_);
  for (const ContactPoint& c : st.contacts) {
    max_penetration_m_ = std::max(max_penetration_m_, c.penetration_m);
  }
  if (!fall_.fallen) {
    fall_ = detect_fall(sim_.model(), data_, scenario_.fall);
    if (fall_.fallen) fall_time_s_ = st.time_s;
  }
}

void ScenarioRunner::step() noexcept {
  const SimState& st = sim_.state();
  tau_command_ = hold_.update(st.q, st.v);
  switch (scenario_.hold.gravity_compensation) {
    case GravityCompensation::kLive:
      break;
    case GravityCompensation::kFrozen:
      tau_command_ += tau_g0_ - hold_.gravity_torques();
      break;
    case GravityCompensation::kOff:
      tau_command_ -= hold_.gravity_torques();
      break;
  }
  sim_.set_torque_command(tau_command_);
  sim_.step();
  update_kinematics();
}

EnergyTerms ScenarioRunner::energy() noexcept {
  const model::Model& m = sim_.model();
  const SimState& st = sim_.state();
  const SimConfig& cfg = sim_.config();
  EnergyTerms e;

  model::crba(m, energy_data_, st.q);
  e.kinetic_J = 0.5 * st.v.dot(energy_data_.M * st.v);
  e.gravity_J = -data_.mass_kg * m.gravity_W.dot(data_.p_WCom);
  e.physics_spring_power_W = data_.mass_kg * m.gravity_W.dot(data_.v_WCom);

  // Posture hold springs (the frozen gravity compensation is a constant torque, potential
  // -tau_g0 . (q - q_ref)).
  const model::JointVector dq = st.q.tail<model::kNumJoints>() - hold_.reference();
  const double kp = scenario_.hold.gains.kp_Nmprad;
  const bool frozen = scenario_.hold.gravity_compensation == GravityCompensation::kFrozen;
  e.pd_spring_J = 0.5 * kp * dq.squaredNorm() - (frozen ? tau_g0_.dot(dq) : 0.0);
  model::JointVector tau_spring = -kp * dq;
  if (frozen) tau_spring += tau_g0_;
  e.pd_spring_power_W = tau_spring.dot(st.v.tail<model::kNumJoints>());

  // Corner springs at the current corner positions. A corner below the plane that the last
  // update did not see yet gets its anchor where it is (what the next update will do).
  if (cfg.contact_enabled) {
    for (int k = 0; k < kNumContacts; ++k) {
      const model::Frame sole = model::sole_frame(static_cast<model::Foot>(k / 4));
      const int b = m.frame_body[model::index(sole)];
      const model::Vec3 r_A = m.X_AF[model::index(sole)].act(Simulator::contact_corner(k));
      const model::Vec3 p = data_.X_WB[b].act(r_A);
      if (!(p.z() < 0.0)) continue;
      const model::Vec3 pdot = data_.X_WB[b].R * (data_.v[b].v + data_.v[b].w.cross(r_A));
      const ContactPoint& c = st.contacts[k];
      const model::Vec3 offset =
          c.in_contact ? model::Vec3(p.x() - c.anchor_W.x(), p.y() - c.anchor_W.y(), 0.0)
                       : model::Vec3::Zero();
      e.contact_spring_J += 0.5 * cfg.contact.normal_stiffness_Npm * p.z() * p.z() +
                            0.5 * cfg.contact.tangential_stiffness_Npm * offset.squaredNorm();
      e.physics_spring_power_W += -cfg.contact.normal_stiffness_Npm * p.z() * pdot.z() -
                                  cfg.contact.tangential_stiffness_Npm * offset.dot(pdot);
    }
  }

  // Joint stops.
  for (int j = 0; j < model::kNumJoints; ++j) {
    const double qj = st.q[7 + j];
    const double excess = qj > m.q_upper_rad[j]   ? qj - m.q_upper_rad[j]
                          : qj < m.q_lower_rad[j] ? qj - m.q_lower_rad[j]
                                                  : 0.0;
    e.joint_stop_J += 0.5 * cfg.joints.stop_stiffness_Nmprad * excess * excess;
    e.physics_spring_power_W += -cfg.joints.stop_stiffness_Nmprad * excess * st.v[6 + j];
  }
  e.total_J = e.kinetic_J + e.gravity_J + e.pd_spring_J + e.contact_spring_J + e.joint_stop_J;
  return e;
}

}  // namespace icub::sim
