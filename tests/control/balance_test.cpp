// The balancing controller closed around the simulator with its sensor models, in one process
// (no CAN): CoM tracking on two feet, the transition to one-foot balance and its hold, a push
// rejected without stepping, model mismatch. Ground truth comes from the simulator.
#include <cmath>
#include <cstdio>
#include <numbers>

#include <gtest/gtest.h>

#include "model/centroidal.hpp"
#include "model/kinematics.hpp"
#include "sim/model_mismatch.hpp"
#include "tests/tools/balance_loop.hpp"

namespace icub::control {
namespace {

using testing::BalanceLoop;
using testing::BalanceLoopConfig;

constexpr double kPeriod = 0.001;

// The simulator's true CoM position and velocity.
struct Truth {
  model::Vec3 p_WCom, v_WCom;
  model::Data data;
};
void truth_of(const sim::Simulator& sim, Truth& t) {
  const model::Model& m = sim.model();
  model::forward_kinematics(m, t.data, sim.state().q, sim.state().v);
  model::centroidal_bias(m, t.data);
  t.p_WCom = t.data.p_WCom;
  t.v_WCom = t.data.v_WCom;
}

// ICP from the true CoM, z0 above the contact plane z = 0.
Eigen::Vector2d true_icp(const Truth& t) {
  const double w0 = std::sqrt(9.81 / t.p_WCom.z());
  return t.p_WCom.head<2>() + t.v_WCom.head<2>() / w0;
}

// Signed distance of a ground point to a foot box (positive inside), foot pose from the truth.
double inside_foot_margin(const Truth& t, model::Foot foot, const Eigen::Vector2d& p_W) {
  const model::Se3& X = t.data.X_WF[model::index(model::sole_frame(foot))];
  const model::Vec3 p_S = X.R.transpose() * (model::Vec3(p_W.x(), p_W.y(), X.p.z()) - X.p);
  const model::FootRectangle& r = model::kFootBox[static_cast<int>(foot)];
  return std::min({p_S.x() - r.x_min, r.x_max - p_S.x(), p_S.y() - r.y_min, r.y_max - p_S.y()});
}

// Height of the lowest corner of a foot box above the ground.
double foot_clearance(const Truth& t, model::Foot foot) {
  const model::Se3& X = t.data.X_WF[model::index(model::sole_frame(foot))];
  double z = 1e9;
  for (int c = 0; c < 4; ++c) z = std::min(z, X.act(model::foot_corner(foot, c)).z());
  return z;
}

// Runs until the controller reaches one-foot balance (requested at 0.5 s); false on a timeout.
bool reach_one_foot(BalanceLoop& loop, int max_ticks = 8000) {
  for (int k = 0; k < max_ticks; ++k) {
    if (k == 500) loop.controller().request_one_foot_balance();
    loop.step();
    if (loop.controller().phase() == Phase::kOneFootBalance) return true;
    if (loop.controller().phase() == Phase::kSafeStop) return false;
  }
  return false;
}

TEST(Balance, TracksALateralComSinusoidOnTwoFeet) {
  BalanceLoopConfig cfg;
  BalanceLoop loop(cfg);
  Truth t;
  const double A = 0.03, f = 0.2, w = 2.0 * std::numbers::pi * f;
  double sum_e2 = 0.0, max_cop_err = 0.0, sum_hdot_e2 = 0.0, sum_hdot2 = 0.0;
  double sum_win_e2 = 0.0, sum_win2 = 0.0;
  model::Vec3 window_desired = model::Vec3::Zero(), window_p0 = model::Vec3::Zero();
  int n = 0, n_win = 0, window_ticks = 0;
  constexpr int kWindow = 100;
  bool have_window = false;
  const double m = loop.sim().model().total_mass_kg;
  for (int k = 0; k < 10500; ++k) {
    const double time = k * kPeriod;
    if (time >= 0.5) {
      const double s = time - 0.5;
      // The sine with its velocity and acceleration, faded in over 1 s.
      const double ramp = std::min(1.0, s);
      loop.controller().set_com_offset(model::Vec3(0.0, ramp * A * std::sin(w * s), 0.0),
                                       model::Vec3(0.0, ramp * A * w * std::cos(w * s), 0.0),
                                       model::Vec3(0.0, -ramp * A * w * w * std::sin(w * s), 0.0));
    }
    loop.step();
    ASSERT_NE(loop.controller().phase(), Phase::kSafeStop) << "at " << time;
    if (time < 1.5) continue;
    truth_of(loop.sim(), t);
    const ControllerDiagnostics& d = loop.controller().diagnostics();
    const model::Vec3 e = t.p_WCom - d.p_WCom_ref;
    sum_e2 += e.head<2>().squaredNorm();
    // CoP measured by the (simulated) F/T sensors against the QP's.
    const model::Vec3 cop_err = loop.controller().estimate().cop_W - d.cop_qp_global_W;
    max_cop_err = std::max(max_cop_err, cop_err.head<2>().norm());
    // Achieved linear momentum rate: the contact forces plus gravity (the simulator's own).
    model::Vec3 f_sum = model::Vec3::Zero();
    for (const sim::ContactPoint& c : loop.sim().state().contacts) f_sum += c.force_W;
    const model::Vec3 hdot = f_sum + m * loop.sim().model().gravity_W;
    sum_hdot_e2 += (hdot - d.hdot_desired_W.head<3>()).squaredNorm();
    sum_hdot2 += d.hdot_desired_W.head<3>().squaredNorm();
    // Over 100 ms windows: the true momentum's change against the desired rate's mean (the
    // contact springs make the instantaneous force sum ring).
    window_desired += d.hdot_desired_W.head<3>() * kPeriod;
    if (++window_ticks == kWindow) {
      const model::Vec3 p_now = m * t.v_WCom;
      if (have_window) {
        const model::Vec3 achieved = (p_now - window_p0) / (kWindow * kPeriod);
        const model::Vec3 desired = window_desired / (kWindow * kPeriod);
        // The lateral component, the one the sinusoid drives (vertically a constant residual
        // of the CoM height's P law shows up as a 1-2 N rate that is never achieved).
        sum_win_e2 += (achieved.y() - desired.y()) * (achieved.y() - desired.y());
        sum_win2 += desired.y() * desired.y();
        ++n_win;
      }
      have_window = true;
      window_p0 = p_now;
      window_desired.setZero();
      window_ticks = 0;
    }
    ++n;
  }
  const double rms = std::sqrt(sum_e2 / n);
  const double hdot_rms = std::sqrt(sum_hdot_e2 / n);
  std::printf(
      "CoM tracking RMS %.2f mm, max |CoP_FT - CoP_QP| %.2f mm; linear momentum rate error "
      "RMS %.2f N per tick (desired RMS %.2f N); lateral, over 100 ms windows: %.2f N "
      "(desired RMS %.2f N)\n",
      rms * 1e3, max_cop_err * 1e3, hdot_rms, std::sqrt(sum_hdot2 / n),
      std::sqrt(sum_win_e2 / n_win), std::sqrt(sum_win2 / n_win));
  EXPECT_LT(rms, 0.005);
  EXPECT_LT(max_cop_err, 0.005);
}

TEST(Balance, MovesToOneFootAndHoldsItTenSeconds) {
  BalanceLoop loop;
  Truth t;
  double max_dtau = 0.0, min_icp_margin = 1e9, min_clear = 1e9, max_swing_force = 0.0;
  model::JointVector tau_prev = model::JointVector::Zero();
  bool have_prev = false;
  int hold_ticks = 0;
  for (int k = 0; k < 20000 && hold_ticks < 10000; ++k) {
    if (k == 500) loop.controller().request_one_foot_balance();
    const Command& c = loop.step();
    ASSERT_NE(c.phase, Phase::kSafeStop) << "at " << k * kPeriod << " s, faults " << c.faults;
    // The contact switch: from the start of the unloading to 0.5 s into the lift.
    const bool switching =
        c.phase == Phase::kUnloadSwing ||
        (c.phase == Phase::kLiftSwing && loop.controller().diagnostics().phase_time_s < 0.5);
    if (have_prev && switching) {
      max_dtau = std::max(max_dtau, (c.tau_Nm - tau_prev).cwiseAbs().maxCoeff());
    }
    tau_prev = c.tau_Nm;
    have_prev = k > 10;
    truth_of(loop.sim(), t);
    const Eigen::Vector2d icp = true_icp(t);
    if (c.phase == Phase::kLiftSwing || c.phase == Phase::kOneFootBalance) {
      min_icp_margin = std::min(min_icp_margin, inside_foot_margin(t, model::Foot::kLeft, icp));
    }
    if (c.phase == Phase::kOneFootBalance) {
      ++hold_ticks;
      min_clear = std::min(min_clear, foot_clearance(t, model::Foot::kRight));
      max_swing_force =
          std::max(max_swing_force, loop.controller().estimate().feet[1].force_W.norm());
    }
  }
  std::printf(
      "one-foot hold %.1f s: right foot clearance >= %.1f mm, its F/T force <= %.2f N, "
      "ICP margin inside the left foot >= %.1f mm (lift and hold), max torque step "
      "across the contact switch %.3f N m per tick\n",
      hold_ticks * kPeriod, min_clear * 1e3, max_swing_force, min_icp_margin * 1e3, max_dtau);
  EXPECT_EQ(hold_ticks, 10000);
  EXPECT_GE(min_clear, 0.02);
  EXPECT_LT(max_swing_force, 5.0);
  EXPECT_GT(min_icp_margin, 0.0);
  // The stated bound: 1 N m per tick (1.8% of the hip pitch's 55.5 N m limit per millisecond);
  // measured 0.47 N m.
  EXPECT_LT(max_dtau, 1.0) << "torques stay continuous through the contact switch";
}

TEST(Balance, RejectsHalfTheBalancingBoundPushOnOneFoot) {
  BalanceLoop loop;
  ASSERT_TRUE(reach_one_foot(loop));
  for (int k = 0; k < 2000; ++k) loop.step();  // settle on one foot
  Truth t;
  truth_of(loop.sim(), t);
  const model::Vec3 com_before = t.p_WCom;
  // J0 = m w0 r_max with r_max the CoP reach toward the push (docs/design.md, targets).
  const double m = loop.sim().model().total_mass_kg;
  const double w0 = std::sqrt(9.81 / t.p_WCom.z());
  const double r_max = -loop.controller().config().contact.cop_rectangle.y_min;
  const double J0 = m * w0 * r_max;
  sim::Push push;
  push.direction_W = -model::Vec3::UnitY();  // toward the swing foot's side
  push.duration_s = 0.1;
  push.force_N = 0.5 * J0 / push.duration_s;
  push.start_s = loop.sim().state().time_s + 0.1;
  ASSERT_TRUE(loop.sim().add_push(push));
  double min_margin = 1e9, max_dev = 0.0;
  int ticks_after = 0;
  const double end = push.start_s + push.duration_s;
  double settle_speed = 1e9, settle_dev = 1e9;
  for (int k = 0; k < 3000; ++k) {
    const Command& c = loop.step();
    ASSERT_EQ(c.phase, Phase::kOneFootBalance) << "no stepping, no safe stop";
    truth_of(loop.sim(), t);
    min_margin = std::min(min_margin, inside_foot_margin(t, model::Foot::kLeft, true_icp(t)));
    max_dev = std::max(max_dev, (t.p_WCom - com_before).head<2>().norm());
    if (loop.sim().state().time_s >= end + 2.0 && ticks_after == 0) {
      settle_speed = t.v_WCom.head<2>().norm();
      settle_dev = (t.p_WCom - com_before).head<2>().norm();
      ++ticks_after;
    }
  }
  std::printf(
      "push %.2f N s (0.5 J0, J0 = %.2f N s): ICP margin >= %.1f mm, CoM excursion "
      "%.1f mm; 2 s after: CoM speed %.2f mm/s, offset %.2f mm\n",
      0.5 * J0, J0, min_margin * 1e3, max_dev * 1e3, settle_speed * 1e3, settle_dev * 1e3);
  EXPECT_GT(min_margin, 0.0) << "the ICP stays inside the foot";
  EXPECT_LT(settle_speed, 0.01);
  EXPECT_LT(settle_dev, 0.01);
}

TEST(Balance, TheHundredHertzProfileReachesAndHoldsOneFoot) {
  BalanceLoopConfig cfg;
  cfg.controller = controller_config_100hz();
  cfg.sim.period_s = 0.01;
  cfg.sim.substeps = 40;  // the same 0.25 ms physics step
  BalanceLoop loop(cfg);
  Truth t;
  double min_clear = 1e9;
  int hold = 0;
  for (int k = 0; k < 1000 && hold < 500; ++k) {  // up to 10 s; hold 5 s
    if (k == 50) loop.controller().request_one_foot_balance();
    const Command& c = loop.step();
    ASSERT_NE(c.phase, Phase::kSafeStop) << "at " << k * 0.01 << " s";
    if (c.phase != Phase::kOneFootBalance) continue;
    ++hold;
    truth_of(loop.sim(), t);
    min_clear = std::min(min_clear, foot_clearance(t, model::Foot::kRight));
  }
  std::printf("100 Hz: one-foot balance held %.1f s, right foot clearance >= %.1f mm\n",
              hold * 0.01, min_clear * 1e3);
  EXPECT_EQ(hold, 500);
  EXPECT_GE(min_clear, 0.02);
}

TEST(Balance, OneFootHoldsWithAMismatchedPlant) {
  sim::ModelMismatch mm;
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u(0.9, 1.1);
  for (int b = 0; b < model::kNumBodies; ++b) {
    mm.mass_scale[b] = u(rng);
    mm.inertia_scale[b] = mm.mass_scale[b];
  }
  mm.realistic_placeholders = true;
  const model::Model plant = sim::perturbed_model(model::icub_model(), mm);
  BalanceLoopConfig cfg;
  cfg.sim.substeps = 8;  // the realistic (small) inertias need the shorter physics step
  BalanceLoop loop(cfg, plant);
  ASSERT_TRUE(reach_one_foot(loop));
  Truth t;
  double min_clear = 1e9;
  for (int k = 0; k < 5000; ++k) {
    ASSERT_EQ(loop.step().phase, Phase::kOneFootBalance) << "at " << k * kPeriod;
    truth_of(loop.sim(), t);
    min_clear = std::min(min_clear, foot_clearance(t, model::Foot::kRight));
  }
  std::printf(
      "mismatched plant (masses x [0.9, 1.1], realistic placeholders): total mass "
      "%.2f kg, right foot clearance >= %.1f mm over 5 s\n",
      plant.total_mass_kg, min_clear * 1e3);
  EXPECT_GE(min_clear, 0.02);
}

}  // namespace
}  // namespace icub::control
