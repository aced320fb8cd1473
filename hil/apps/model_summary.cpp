#include "hil/apps/model_summary.hpp"

#include <cmath>
#include <cstdio>
#include <numbers>
#include <ostream>
#include <string>

#include "model/centroidal.hpp"
#include "model/kinematics.hpp"
#include "model/postures.hpp"

namespace icub::hil {
namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;

std::string fmt(const char* f, auto... args) {
  char buf[256];
  std::snprintf(buf, sizeof buf, f, args...);
  return buf;
}

model::ConfigVector home_configuration() {
  model::ConfigVector q = model::neutral_configuration();
  q.tail<model::kNumJoints>() = model::home_posture_rad();
  return q;
}

void print_posture(std::ostream& out, const char* label, const model::ConfigVector& q) {
  const model::Model& m = model::icub_model();
  model::Data d;
  model::forward_kinematics(m, d, q);
  model::center_of_mass(m, d);
  const auto& l = model::frame_pose(d, model::Frame::kLeftSole);
  const auto& r = model::frame_pose(d, model::Frame::kRightSole);
  const double z_sole = 0.5 * (l.p.z() + r.p.z());
  out << fmt(
      "  %-22s CoM height above soles %.4f m, CoM x in sole frame %+.4f m, feet %.4f m apart\n",
      label, d.p_WCom.z() - z_sole, (l.R.transpose() * (d.p_WCom - l.p)).x(), (l.p - r.p).norm());
}

}  // namespace

int print_model_summary(std::ostream& out) {
  const model::Model& m = model::icub_model();
  out << fmt("Model %s, from %s (sha256 %.12s...)\n", model::generated::kRobotName,
             model::generated::kSourceName, model::generated::kSourceSha256);
  out << fmt("  %d controlled joints, %d bodies, nq = %d, nv = %d, total mass %.4f kg\n",
             model::kNumJoints, model::kNumBodies, model::kNq, model::kNv, m.total_mass_kg);
  out << "\n  #  joint               lower(deg) upper(deg) effort(Nm)\n";
  for (int j = 0; j < model::kNumJoints; ++j) {
    out << fmt("  %2d %-20s %9.2f %10.2f %10.1f\n", j, model::kJointNames[j],
               m.q_lower_rad[j] * kDeg, m.q_upper_rad[j] * kDeg, m.effort_limit_Nm[j]);
  }
  out << "\n  locked joints:";
  for (int k = 0; k < model::generated::kNumLockedJoints; ++k) {
    out << fmt(" %s=%g", model::generated::kLockedJoints[k].name,
               model::generated::kLockedJoints[k].value);
  }
  out << "\n\n";
  print_posture(out, "all joints at zero:", model::neutral_configuration());
  print_posture(out, "home posture:", home_configuration());

  model::Data d;
  model::forward_kinematics(m, d, model::neutral_configuration());
  out << "\n  frames of interest at q = 0 (world = root frame), position (m):\n";
  for (int k = 0; k < model::kNumFrames; ++k) {
    const auto& X = d.X_WF[k];
    out << fmt("    %-10s on body %-12s (% .4f, % .4f, % .4f)\n", model::kFrameNames[k].data(),
               model::generated::kBodies[m.frame_body[k]].name, X.p.x(), X.p.y(), X.p.z());
  }
  return 0;
}

}  // namespace icub::hil
