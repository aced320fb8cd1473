// Drop from 5 cm: after settling, the penetration is within 5 % of the contact
// model's static compression; the peak is bounded and reported; the total energy (kinetic,
// gravity, PD springs, contact springs) never grows. Run on sim/scenarios/drop_5cm.yaml.
//
// Static compression. The 8 corners share the weight, unevenly (the CoM is behind the boxes'
// centres, so the heels carry more), so a single corner's depth says little. At rest the normal
// force of a corner in contact is k_n d (its damper is idle) and a lifted corner has d = 0 and
// f = 0, so sum_k d_k = sum_k f_k / k_n = m g / k_n whichever corners carry the load: the MEAN
// depth over the 8 corners equals the static compression m g / (8 k_n) (0.405 mm), and that is
// what is compared, together with sum f_n / (8 k_n).
//
// Energy. E = 1/2 v^T M v + m g z_com + PD springs + corner springs (+ joint stops, idle here),
// from sim::ScenarioRunner::energy(). The posture hold's live gravity compensation is not
// conservative: computed for feet on the ground, it does work on the joints in flight (with it E
// rises by about 0.3 J during the 0.1 s fall). drop_5cm.yaml therefore freezes it at its initial
// value: a constant torque tau_g0 with potential -tau_g0 . (q - q_ref), counted in the PD term.
// What may still make E rise between two controller steps, and the allowance for each:
//  1. Semi-implicit Euler with sub-step h conserves, to first order, the modified energy
//     E + (h/2) P, with P the power of the conservative forces (exactly, for a linear spring or a
//     constant force), so E itself oscillates by (h/2) |P|: between steps it may rise by up to
//     (h/2) (|P_n| + |P_n+1|), P summed over gravity, the corner and stop springs and the PD
//     springs. This also covers a corner's spring energy that appears when it first penetrates
//     within a sub-step (1/2 k d^2 with d <= h v).
//  2. The controller holds the PD spring torque -kp (q_n - q_ref) over the period (zero-order
//     hold). A held spring does work -kp (q_n - q_ref) dq where the spring stores
//     kp (q_mean - q_ref) dq: the difference is exactly 1/2 kp |q_n+1 - q_n|^2 per period.
//  3. The actuators apply tau_act, not the command tau_n (first-order lag, saturation): their
//     extra work over the period is at most sum_j max|tau_act,j - tau_n,j| |q_n+1,j - q_n,j|,
//     with the deviation largest at the start of the period (the lag only shrinks it).
//  4. The held PD damper torque -kd v_n does work -kd v_n . dq, which is positive for a joint
//     only when it reverses within the period: at most kd sum_j max(0, -v_n,j dq_j).
// The simulator's own dampers (joint damping, contact dampers) and slipping only remove energy
// (up to O(h^3) at a velocity reversal within a sub-step, negligible beside term 1). The test runs
// twice: with ideal actuators (time constant 0: term 3 vanishes) and with the shipped 2 ms lag.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include <gtest/gtest.h>

#include "sim/scenario.hpp"

namespace icub::sim {
namespace {

struct DropResult {
  double static_compression_m = 0.0;  // m g / (8 k_n)
  double peak_penetration_m = 0.0;    // deepest corner, whole run
  double peak_time_s = 0.0;
  double first_contact_s = -1.0;
  double settled_mean_error = 0.0;   // max |mean depth / static - 1| after settling
  double settled_force_error = 0.0;  // max |sum f_n / (8 k_n) / static - 1| after settling
  int corners_lifted_after_settling = 0;
  double e0_J = 0.0, e_end_J = 0.0;
  double max_rise_J = 0.0;                // largest E_n+1 - E_n
  double max_rise_over_allowance = -1e9;  // largest (E_n+1 - E_n) / allowance_n
  double max_allowance_J = 0.0;
  int violations = 0;
  double flight_rise_J = 0.0;  // E at first contact - E0
  bool fallen = false;
};

// After the impact (at 0.1 s) the vertical bounce decays within 0.1 s; the body's sway on the PD
// springs takes longer but hardly changes the mean depth. The run ends at kEnd_s (the scenario
// file's own duration is longer, for the CSV).
constexpr double kSettled_s = 1.0;
constexpr double kEnd_s = 2.0;

DropResult run_drop(const Scenario& s) {
  ScenarioRunner runner(s);
  const ContactParams& cp = s.sim.contact;
  const double kp = s.hold.gains.kp_Nmprad;
  const double h = s.sim.period_s / s.sim.substeps;
  const double weight = runner.plant().total_mass_kg * -runner.plant().gravity_W.z();
  DropResult r;
  r.static_compression_m = weight / (kNumContacts * cp.normal_stiffness_Npm);

  EnergyTerms e = runner.energy();
  r.e0_J = e.total_J;
  const auto steps = static_cast<long>(std::llround(kEnd_s / s.sim.period_s));
  for (long n = 1; n <= steps; ++n) {
    const model::ConfigVector q_before = runner.simulator().state().q;
    const model::JointVector tau_act_before = runner.simulator().state().tau_actuator_Nm;
    const model::JointVector v_before = runner.simulator().state().v.tail<model::kNumJoints>();
    runner.step();
    const SimState& st = runner.simulator().state();
    const EnergyTerms e_next = runner.energy();

    // Allowance for this period (see the file comment).
    const model::JointVector dq =
        st.q.tail<model::kNumJoints>() - q_before.tail<model::kNumJoints>();
    const model::JointVector tau_cmd = runner.torque_command();
    // Largest actuator deviation from the held command over the period: at its start.
    const model::JointVector deviation =
        (tau_act_before - tau_cmd).cwiseAbs().cwiseMax((st.tau_actuator_Nm - tau_cmd).cwiseAbs());
    const double integrator =
        0.5 * h *
        (std::abs(e.physics_spring_power_W) + std::abs(e.pd_spring_power_W) +
         std::abs(e_next.physics_spring_power_W) + std::abs(e_next.pd_spring_power_W));
    const double zoh = 0.5 * kp * dq.squaredNorm();
    const double actuator = deviation.dot(dq.cwiseAbs());
    const double damper =
        s.hold.gains.kd_Nmsprad * (-v_before.cwiseProduct(dq)).cwiseMax(0.0).sum();
    const double allowance = integrator + zoh + actuator + damper;
    const double rise = e_next.total_J - e.total_J;
    r.max_rise_J = std::max(r.max_rise_J, rise);
    r.max_allowance_J = std::max(r.max_allowance_J, allowance);
    if (rise > 0.0)
      r.max_rise_over_allowance = std::max(r.max_rise_over_allowance, rise / allowance);
    if (rise > allowance) ++r.violations;
    e = e_next;

    double deepest = 0.0, mean_depth = 0.0, sum_fn = 0.0;
    int in_contact = 0;
    for (const ContactPoint& c : st.contacts) {
      deepest = std::max(deepest, c.penetration_m);
      mean_depth += c.penetration_m / kNumContacts;
      sum_fn += c.force_W.z();
      in_contact += c.in_contact ? 1 : 0;
    }
    if (in_contact > 0 && r.first_contact_s < 0.0) {
      r.first_contact_s = st.time_s;
      r.flight_rise_J = e.total_J - r.e0_J;
    }
    if (deepest > r.peak_penetration_m) {
      r.peak_penetration_m = deepest;
      r.peak_time_s = st.time_s;
    }
    if (st.time_s >= kSettled_s) {
      r.settled_mean_error =
          std::max(r.settled_mean_error, std::abs(mean_depth / r.static_compression_m - 1.0));
      const double from_forces = sum_fn / (kNumContacts * cp.normal_stiffness_Npm);
      r.settled_force_error =
          std::max(r.settled_force_error, std::abs(from_forces / r.static_compression_m - 1.0));
      r.corners_lifted_after_settling =
          std::max(r.corners_lifted_after_settling, kNumContacts - in_contact);
    }
  }
  r.e_end_J = e.total_J;
  r.fallen = runner.fall().fallen;
  return r;
}

void report(const char* label, const DropResult& r, const Scenario& s) {
  const double weight = model::icub_model().total_mass_kg * 9.81;
  const double k = s.sim.contact.normal_stiffness_Npm;
  const double drop = s.initial.drop_height_m;
  std::printf(
      "%s:\n"
      "  first contact at %.4f s; peak penetration %.3f mm at %.4f s (static compression %.4f mm;\n"
      "  undamped 8-corner estimate %.2f mm; single-corner energy bound %.2f mm)\n"
      "  after %.1f s: mean depth within %.3f %% of static, sum f_n/(8 k) within %.3f %%, corners "
      "lifted %d\n"
      "  energy: E0 %.4f J, end %.4f J (%.4f J dissipated), in flight %+.2e J;\n"
      "  largest rise per step %.3e J, largest rise / allowance %.4f, largest allowance %.3e J, "
      "violations %d\n",
      label, r.first_contact_s, r.peak_penetration_m * 1e3, r.peak_time_s,
      r.static_compression_m * 1e3, std::sqrt(2.0 * weight * drop / (kNumContacts * k)) * 1e3,
      std::sqrt(2.0 * weight * (drop + 0.02) / k) * 1e3, kSettled_s, r.settled_mean_error * 100.0,
      r.settled_force_error * 100.0, r.corners_lifted_after_settling, r.e0_J, r.e_end_J,
      r.e0_J - r.e_end_J, r.flight_rise_J, r.max_rise_J, r.max_rise_over_allowance,
      r.max_allowance_J, r.violations);
}

void expect_drop(const DropResult& r, const Scenario& s) {
  EXPECT_FALSE(r.fallen);
  EXPECT_GT(r.first_contact_s, 0.09) << "a 5 cm fall takes sqrt(2 h / g) = 0.101 s";
  EXPECT_LT(r.first_contact_s, 0.11);
  EXPECT_LT(r.settled_mean_error, 0.05) << "mean penetration within 5 % of the static compression";
  EXPECT_LT(r.settled_force_error, 0.05);
  // Bounded peak: not above what the whole drop energy (m g over the drop height plus 2 cm of
  // CoM sag) could compress a single corner by, and deeper than static (it is an impact).
  const double weight = model::icub_model().total_mass_kg * 9.81;
  const double bound = std::sqrt(2.0 * weight * (s.initial.drop_height_m + 0.02) /
                                 s.sim.contact.normal_stiffness_Npm);
  EXPECT_LT(r.peak_penetration_m, bound);
  EXPECT_GT(r.peak_penetration_m, 2.0 * r.static_compression_m);
  EXPECT_EQ(r.violations, 0) << "energy rose more than the integrator, hold and actuator allow";
  EXPECT_LT(r.e_end_J, r.e0_J);
}

Scenario drop_scenario() {
  return load_scenario(std::string(ICUB_SCENARIO_DIR) + "/drop_5cm.yaml");
}

TEST(Drop, IdealActuators) {
  Scenario s = drop_scenario();
  s.sim.joints.actuator_time_constant_s = 0.0;
  const DropResult r = run_drop(s);
  report("drop 5 cm, ideal actuators", r, s);
  expect_drop(r, s);
}

TEST(Drop, ShippedActuatorLag) {
  const Scenario s = drop_scenario();
  ASSERT_GT(s.sim.joints.actuator_time_constant_s, 0.0);
  const DropResult r = run_drop(s);
  report("drop 5 cm, 2 ms actuator lag", r, s);
  expect_drop(r, s);
}

}  // namespace
}  // namespace icub::sim
