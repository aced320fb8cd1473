#include "hil/experiments/crossing_reach.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <stdexcept>

#include <Eigen/Geometry>

#include "model/centroidal.hpp"
#include "model/kinematics.hpp"
#include "model/postures.hpp"

namespace icub::hil {
namespace {

using model::Foot;
using model::Se3;
using model::Vec3;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr Foot kFeet[2] = {Foot::kLeft, Foot::kRight};

int joint(Foot foot, const char* name) {
  const std::string full = std::string(foot == Foot::kLeft ? "l_" : "r_") + name;
  const int j = model::joint_index(full);
  if (j < 0) throw std::logic_error("crossing reach: the model has no joint " + full);
  return j;
}

// The joint's origin: its child body's frame origin (model.hpp: body b moved by joint b - 1).
Vec3 joint_origin(const model::Data& data, int j) {
  return data.X_WB[static_cast<std::size_t>(model::body_of_joint(j))].p;
}

// The full configuration for the root_link pose X_WRoot and joints q.
model::ConfigVector configuration(const model::Model& model, const Se3& X_WRoot,
                                  const model::JointVector& q) {
  const Se3 X_WB0 = X_WRoot * model.X_AF[model::index(model::Frame::kRoot)].inverse();
  Eigen::Quaterniond quat(X_WB0.R);
  quat.normalize();
  model::ConfigVector c = model::neutral_configuration();
  c.head<3>() = X_WB0.p;
  c.segment<4>(3) << quat.x(), quat.y(), quat.z(), quat.w();
  c.tail<model::kNumJoints>() = q;
  return c;
}

void consider(LegsClearance& c, double d, BodyRef a, BodyRef b) {
  if (d < c.distance_m) c = {d, a, b};
}

// The sole pose with its z axis vertical and its heading (the foot flat).
Se3 flat(const Se3& X) {
  const Vec3 x = X.R.col(0);
  const double yaw = std::atan2(x.y(), x.x());
  return {Eigen::AngleAxisd(yaw, Vec3::UnitZ()).toRotationMatrix(), X.p};
}

// The tick's IK caps its iterations for time; from the lifted foot to a far target it may need
// more, and the analysis has the time.
control::LegIkConfig analysis_ik() {
  control::LegIkConfig c;
  c.max_iterations = 100;
  return c;
}

}  // namespace

std::string body_name(BodyRef b) {
  static const char* const kBodies[] = {"thigh", "shank", "foot box"};
  return std::string(b.foot == Foot::kLeft ? "left " : "right ") +
         kBodies[static_cast<int>(b.body)];
}

LegShapes leg_shapes(const model::Data& data) {
  LegShapes s;
  for (const Foot f : kFeet) {
    const auto i = static_cast<std::size_t>(f);
    const Vec3 hip = joint_origin(data, joint(f, "hip_roll"));
    const Vec3 knee = joint_origin(data, joint(f, "knee"));
    const Vec3 ankle = joint_origin(data, joint(f, "ankle_pitch"));
    s.thigh[i] = {hip, knee};
    s.shank[i] = {knee, ankle};
    const model::FootRectangle& r = model::kFootBox[i];
    const Se3& X_WS = data.X_WF[static_cast<std::size_t>(model::index(model::sole_frame(f)))];
    const Vec3 centre_S(0.5 * (r.x_min + r.x_max), 0.5 * (r.y_min + r.y_max),
                        -model::kSoleAboveContactPlane_m + 0.5 * kFootBoxThickness_m);
    s.foot[i].pose = {X_WS.R, X_WS.act(centre_S)};
    s.foot[i].half_size =
        Vec3(0.5 * (r.x_max - r.x_min), 0.5 * (r.y_max - r.y_min), 0.5 * kFootBoxThickness_m);
  }
  return s;
}

LegsClearance legs_clearance(const LegShapes& s) {
  constexpr auto L = static_cast<std::size_t>(Foot::kLeft),
                 R = static_cast<std::size_t>(Foot::kRight);
  const std::array<const Segment*, 2> caps_l = {&s.thigh[L], &s.shank[L]};
  const std::array<const Segment*, 2> caps_r = {&s.thigh[R], &s.shank[R]};
  const double radius[2] = {kThighRadius_m, kShankRadius_m};
  const LegBody body[2] = {LegBody::kThigh, LegBody::kShank};
  LegsClearance c{std::numeric_limits<double>::infinity(), {}, {}};
  for (int i = 0; i < 2; ++i) {
    const BodyRef li{Foot::kLeft, body[i]}, ri{Foot::kRight, body[i]};
    for (int j = 0; j < 2; ++j) {
      consider(c, segment_segment_distance(*caps_l[i], *caps_r[j]) - radius[i] - radius[j], li,
               {Foot::kRight, body[j]});
    }
    consider(c, segment_box_distance(*caps_l[i], s.foot[R]) - radius[i], li,
             {Foot::kRight, LegBody::kFootBox});
    consider(c, segment_box_distance(*caps_r[i], s.foot[L]) - radius[i], ri,
             {Foot::kLeft, LegBody::kFootBox});
  }
  consider(c, box_box_distance(s.foot[L], s.foot[R]), {Foot::kLeft, LegBody::kFootBox},
           {Foot::kRight, LegBody::kFootBox});
  return c;
}

OneFootPosture one_foot_posture(const model::Model& model, const control::SequenceConfig& seq,
                                Foot stance) {
  // Standing at home with the stance sole level at the origin (as the simulator levels a sole).
  model::Data data;
  const model::JointVector q_home = model::home_posture_rad();
  model::ConfigVector c = model::neutral_configuration();
  c.tail<model::kNumJoints>() = q_home;
  model::forward_kinematics(model, data, c);
  const Se3 X_B0S = model::frame_pose(data, model::sole_frame(stance));
  const Se3 X_SB0 = X_B0S.inverse();
  const Se3 X_SRoot_home = X_SB0 * model.X_AF[model::index(model::Frame::kRoot)];
  model::forward_kinematics(model, data, configuration(model, X_SRoot_home, q_home));
  model::center_of_mass(model, data);
  const Vec3 p_SCom_home = data.p_WCom;
  std::array<Se3, 2> X_SSole;
  for (const Foot f : kFeet)
    X_SSole[static_cast<std::size_t>(f)] = flat(model::frame_pose(data, model::sole_frame(f)));
  X_SSole[static_cast<std::size_t>(stance)] = Se3{};
  X_SSole[static_cast<std::size_t>(model::other(stance))].p.z() += seq.lift_height_m;

  const Vec3 p_SCom(seq.com_target_x_m, model::outer_side(stance) * seq.com_target_y_m,
                    p_SCom_home.z() - seq.com_lowering_m);
  control::LegIk ik(model);
  OneFootPosture p;
  p.stance = stance;
  const control::BaseForComResult r =
      ik.solve_base_for_com(p_SCom, X_SRoot_home, X_SSole[0], X_SSole[1], q_home, p.q);
  p.X_SRoot = r.X_WRoot;
  // The lifted swing sole, flat where it stood (home: the soles 0.215 m apart), is a few mm out
  // of the leg's reach with the pelvis over the stance foot (the ankle roll at its limit); only
  // the CoM and the stance leg must hold.
  p.valid = r.valid && r.com_residual_W.norm() <= ik.config().com_tolerance_m &&
            r.legs[stance].converged();
  return p;
}

CrossingReachAnalysis::CrossingReachAnalysis(const model::Model& model,
                                             const OneFootPosture& posture,
                                             const CrossingReachConfig& config)
    : model_(model), posture_(posture), config_(config), ik_(model, analysis_ik()) {}

Se3 CrossingReachAnalysis::swing_target(double x_m, double across_m) const noexcept {
  return {model::Mat3::Identity(), Vec3(x_m, model::outer_side(posture_.stance) * across_m, 0.0)};
}

PlacementCheck CrossingReachAnalysis::check(double x_m, double across_m) {
  const Foot swing = model::other(posture_.stance);
  control::LegJointVector q_leg = ik_.leg_values(swing, posture_.q);
  PlacementCheck c;
  c.ik = ik_.solve_leg(swing, posture_.X_SRoot, swing_target(x_m, across_m), q_leg).status;
  if (c.ik != control::LegIkStatus::kConverged) return c;
  model::JointVector q = posture_.q;
  for (int k = 0; k < control::kLegJoints; ++k)
    q[ik_.leg_joints(swing)[static_cast<std::size_t>(k)]] = q_leg[k];
  model::forward_kinematics(model_, data_, configuration(model_, posture_.X_SRoot, q));
  c.clearance = legs_clearance(leg_shapes(data_));
  c.fits = c.clearance.distance_m >= config_.min_clearance_m;
  return c;
}

ReachAtX CrossingReachAnalysis::reach_at(double x_m) {
  ReachAtX r;
  r.x_m = x_m;
  r.reach_m = kNaN;
  double beyond = kNaN;
  PlacementCheck fit;
  const long n = std::lround((config_.scan_from_m - config_.scan_to_m) / config_.scan_step_m);
  for (long k = 0; k <= n; ++k) {
    const double a = config_.scan_from_m - static_cast<double>(k) * config_.scan_step_m;
    fit = check(x_m, a);
    if (fit.fits) {
      r.reach_m = a;
      break;
    }
    beyond = a;
  }
  if (std::isnan(r.reach_m) || std::isnan(beyond)) {
    r.clearance_m = fit.fits ? fit.clearance.distance_m : kNaN;
    return r;
  }
  while (beyond - r.reach_m > config_.resolution_m) {
    const double mid = 0.5 * (beyond + r.reach_m);
    const PlacementCheck m = check(x_m, mid);
    if (m.fits) {
      r.reach_m = mid;
      fit = m;
    } else {
      beyond = mid;
    }
  }
  r.clearance_m = fit.clearance.distance_m;
  const PlacementCheck out = check(x_m, beyond);
  r.limit =
      out.ik == control::LegIkStatus::kConverged ? ReachLimit::kClearance : ReachLimit::kLegReach;
  r.beyond = out.clearance;
  return r;
}

CrossingReach CrossingReachAnalysis::run() {
  CrossingReach r;
  r.stance = posture_.stance;
  r.valid = posture_.valid;
  r.min_clearance_m = config_.min_clearance_m;
  if (!r.valid) return r;
  const long n = std::lround((config_.x_max_m - config_.x_min_m) / config_.x_step_m);
  for (long k = 0; k <= n; ++k) {
    const double x = config_.x_min_m + static_cast<double>(k) * config_.x_step_m;
    r.at.push_back(reach_at(std::abs(x) < 1e-12 ? 0.0 : x));
  }
  for (std::size_t k = 0; k < r.at.size(); ++k) {
    const ReachAtX& a = r.at[k];
    if (std::abs(a.x_m) < std::abs(r.at[r.at_zero].x_m)) r.at_zero = k;
    const ReachAtX& b = r.at[r.best];
    if (std::isnan(a.reach_m)) continue;
    const bool tie = std::abs(a.reach_m - b.reach_m) <= config_.resolution_m;
    if (std::isnan(b.reach_m) || (!tie && a.reach_m > b.reach_m) ||
        (tie && std::abs(a.x_m) < std::abs(b.x_m))) {
      r.best = k;
    }
  }
  return r;
}

namespace {

// "right shank - left shank": the swing leg's body first.
std::string pair_name(const LegsClearance& c, Foot stance) {
  const bool swing_first = c.a.foot != stance;
  return body_name(swing_first ? c.a : c.b) + " - " + body_name(swing_first ? c.b : c.a);
}

std::string limit_text(const ReachAtX& r, Foot stance) {
  switch (r.limit) {
    case ReachLimit::kClearance:
      return pair_name(r.beyond, stance);
    case ReachLimit::kLegReach:
      return "the swing leg's reach within its joint limits";
    case ReachLimit::kNone:
      break;
  }
  return std::isnan(r.reach_m) ? "nothing fits" : "the scan's end";
}

}  // namespace

std::string crossing_reach_line(const CrossingReach& r, const control::StepLimits& limits,
                                double bound_clearance_m) {
  const char* stance = r.stance == Foot::kLeft ? "left" : "right";
  char buf[640];
  if (!r.valid || r.at.empty()) {
    std::snprintf(buf, sizeof buf,
                  "%s: crossing reach not computed (the one-foot posture is out of the IK's reach "
                  "within the joint limits)",
                  stance);
    return buf;
  }
  const ReachAtX& z = r.at[r.at_zero];
  const ReachAtX& b = r.at[r.best];
  char placement[256];
  if (limits.allow_crossing) {
    std::snprintf(placement, sizeof placement, "the placement allows crossing (allow_crossing)");
  } else {
    int n = std::snprintf(
        placement, sizeof placement, "the placement %s (min_lateral_offset_m %g m",
        limits.min_lateral_offset_m > 0.0 ? "forbids crossing" : "allows crossing up to",
        limits.min_lateral_offset_m);
    if (!std::isnan(bound_clearance_m) && n > 0 && n < static_cast<int>(sizeof placement)) {
      n += std::snprintf(placement + n, sizeof placement - static_cast<std::size_t>(n),
                         ": at x = 0 the legs are then %.1f mm apart", 1000.0 * bound_clearance_m);
    }
    if (n > 0 && n + 1 < static_cast<int>(sizeof placement)) std::strcat(placement, ")");
  }
  std::snprintf(
      buf, sizeof buf,
      "%s: crossing reach %+.3f m across the stance sole's line at x = 0, limited by %s "
      "(best %+.3f m at x = %+.3f m, %s; < 0: no crossing, the swing sole stays on its own "
      "side), legs >= %g cm apart; %s",
      stance, z.reach_m, limit_text(z, r.stance).c_str(), b.reach_m, b.x_m,
      limit_text(b, r.stance).c_str(), 100.0 * r.min_clearance_m, placement);
  return buf;
}

std::string crossing_reach_summary(const model::Model& model, const control::ControllerConfig& c,
                                   Foot stance) {
  CrossingReachAnalysis a(model, one_foot_posture(model, c.sequence, stance));
  const CrossingReach r = a.run();
  double bound = std::numeric_limits<double>::quiet_NaN();
  const control::StepLimits& limits = c.step.limits;
  if (r.valid && !limits.allow_crossing) {
    const PlacementCheck at = a.check(0.0, -limits.min_lateral_offset_m);
    if (at.ik == control::LegIkStatus::kConverged) bound = at.clearance.distance_m;
  }
  return crossing_reach_line(r, limits, bound);
}

}  // namespace icub::hil
