// Standing with the gravity-compensated PD hold: after settling (from 1 s to 10 s)
// the sum of the contact forces equals m g within 0.5 %, no contact anchor slips, and the CoM
// drifts less than 1 mm. Run on sim/scenarios/standing.yaml, on the nominal plant and on a
// perturbed one (realistic placeholder inertias and mass errors of a few per cent that the
// posture hold, which keeps the nominal model, does not know about).
//
// Why the scenario starts "settled". Placed with zero compression (Simulator::reset_standing),
// the robot sinks 0.4 mm into the corner springs and, because its CoM is 31 mm behind the centre
// of the foot boxes, rocks about 2 mrad backwards onto its heels: the static equilibrium of the
// contact model is 1 mm further back than the start. The posture hold reaches it through its
// slowest mode, the whole body swaying on the PD springs of ankles, knees and hips (period about
// 2.3 s, damping ratio about 0.05 with kp 100, kd 2: the sway's damping comes from the joints' kd
// and 1 N m s/rad of joint damping, acting on about 7 kg m^2 about the ankles), so the CoM still
// swings by about +-0.75 mm between 1 s and 10 s (1.5 mm peak to peak, measured below). That
// drift scales with 1/k_n of the contact (0.13 mm at k_n = 1e6 N/m) and hardly depends on the
// contact damping (300 to 1500 N s/m per corner: within 3 %; from about 2000 N s/m the explicit
// contact damper on the 0.65 kg foot is unstable at the 0.25 ms sub-step and the corners slip).
// More PD damping shortens it but is bounded by the light distal links (kp 100: kd 20 still gives
// 0.5 mm, and makes a free-floating robot's ankles unstable at 1 kHz once the placeholder
// inertias are realistic; kd 30 does so even with the Gazebo ones). So the fix is the initial
// state, not the gains: standing.yaml starts at the static equilibrium
// (sim::settled_standing_configuration) with the default gains (kp 100, kd 2); the unsettled
// start is run below for reference, unasserted.
//
// The perturbed plant runs 8 sub-steps per period instead of 4. With realistic placeholder
// inertias the foot's rotation about the ankle axes has about 0.002 to 0.004 kg m^2 and meets the
// contact dampers (4 corners x 1000 N s/m, 36 to 80 mm from the axes across the foot and 75 mm
// below them): h c / I reaches 2 to 3 at h = 0.25 ms, beyond the explicit damper's stability
// limit of 2, and the feet chatter (sum f_z off by 50 %, corners slipping). At h = 0.125 ms it is
// stable (so it is with 4 sub-steps and contact damping <= 500 N s/m).
//
// Built twice (tests/sim/scenario_tests.cmake): standing_test runs the 1 s to 10 s window
// (label sim: about 1 s in Release, too slow under ASan); standing_short_test, with
// ICUB_STANDING_SHORT, runs the same checks from 0.2 s to 1.2 s (label unit, also under ASan).
#include <algorithm>
#include <cstdio>
#include <string>

#include <gtest/gtest.h>

#include "sim/scenario.hpp"

namespace icub::sim {
namespace {

#if defined(ICUB_STANDING_SHORT)
#define ICUB_STANDING_SUITE StandingShort
constexpr double kSettle_s = 0.2;
constexpr double kEnd_s = 1.2;
#else
#define ICUB_STANDING_SUITE Standing
constexpr double kSettle_s = 1.0;
constexpr double kEnd_s = 10.0;
#endif

struct StandingResult {
  double max_force_error = 0.0;   // max |sum f_z / (m g) - 1| after settling
  double mean_force_error = 0.0;  // mean of the same
  int slips = 0;                  // corner updates flagged slipping after settling
  int slips_before = 0;           // ... and during settling
  bool anchors_kept = true;       // anchors at the end == anchors at kSettle_s, bit for bit
  double com_drift_m = 0.0;       // max |p_WCom(t) - p_WCom(kSettle_s)| after settling
  model::Vec3 com_peak_to_peak_m = model::Vec3::Zero();
  bool fallen = false;
};

StandingResult run_standing(const Scenario& scenario) {
  ScenarioRunner runner(scenario);
  const double weight = runner.plant().total_mass_kg * -runner.plant().gravity_W.z();
  const double period = scenario.sim.period_s;
  const auto steps = static_cast<long>(std::llround(kEnd_s / period));
  const auto settle = static_cast<long>(std::llround(kSettle_s / period));
  StandingResult r;
  model::Vec3 com0 = model::Vec3::Zero(), lo = model::Vec3::Constant(1e9), hi = -lo;
  std::array<model::Vec3, kNumContacts> anchors{};
  long n_after = 0;
  for (long n = 1; n <= steps; ++n) {
    runner.step();
    const SimState& st = runner.simulator().state();
    if (n < settle) {
      for (const ContactPoint& c : st.contacts) r.slips_before += c.slipping ? 1 : 0;
      continue;
    }
    const model::Vec3& com = runner.kinematics().p_WCom;
    if (n == settle) {
      com0 = com;
      for (int k = 0; k < kNumContacts; ++k) anchors[k] = st.contacts[k].anchor_W;
    }
    double fz = 0.0;
    for (const ContactPoint& c : st.contacts) {
      fz += c.force_W.z();
      r.slips += c.slipping ? 1 : 0;
    }
    const double err = std::abs(fz / weight - 1.0);
    r.max_force_error = std::max(r.max_force_error, err);
    r.mean_force_error += err;
    ++n_after;
    r.com_drift_m = std::max(r.com_drift_m, (com - com0).norm());
    lo = lo.cwiseMin(com);
    hi = hi.cwiseMax(com);
  }
  r.mean_force_error /= static_cast<double>(n_after);
  r.com_peak_to_peak_m = hi - lo;
  for (int k = 0; k < kNumContacts; ++k) {
    r.anchors_kept =
        r.anchors_kept && runner.simulator().state().contacts[k].anchor_W == anchors[k];
  }
  r.fallen = runner.fall().fallen;
  return r;
}

void report(const char* label, const StandingResult& r) {
  std::printf(
      "%s, %.1f s to %.1f s: sum f_z vs m g: max error %.2e (mean %.2e); slips %d (during settling "
      "%d); CoM drift "
      "%.4f mm (peak to peak x %.4f, y %.4f, z %.4f mm)\n",
      label, kSettle_s, kEnd_s, r.max_force_error, r.mean_force_error, r.slips, r.slips_before,
      r.com_drift_m * 1e3, r.com_peak_to_peak_m.x() * 1e3, r.com_peak_to_peak_m.y() * 1e3,
      r.com_peak_to_peak_m.z() * 1e3);
}

void expect_standing(const StandingResult& r) {
  EXPECT_FALSE(r.fallen);
  EXPECT_LT(r.max_force_error, 0.005) << "sum of contact forces = m g within 0.5 %";
  EXPECT_EQ(r.slips, 0) << "no contact anchor slips after settling";
  EXPECT_TRUE(r.anchors_kept) << "the anchors did not move after settling";
  EXPECT_LT(r.com_drift_m, 1e-3) << "CoM drift under 1 mm";
}

Scenario standing_scenario() {
  return load_scenario(std::string(ICUB_SCENARIO_DIR) + "/standing.yaml");
}

TEST(ICUB_STANDING_SUITE, NominalPlantHoldsStill) {
  const StandingResult r = run_standing(standing_scenario());
  report("nominal plant", r);
  expect_standing(r);
}

TEST(ICUB_STANDING_SUITE, PerturbedPlantHoldsStill) {
  // Realistic placeholder inertias and a few per cent of mass error on the heavy bodies; the
  // posture hold keeps the nominal model, so its gravity compensation is off by about 1 %.
  Scenario s = standing_scenario();
  s.mismatch.realistic_placeholders = true;
  s.sim.substeps = 8;  // see the file comment
  auto body = [](const char* name) {
    for (int b = 0; b < model::kNumBodies; ++b) {
      if (std::string(model::generated::kBodies[b].name) == name) return b;
    }
    ADD_FAILURE() << "no body " << name;
    return 0;
  };
  s.mismatch.mass_scale[body("chest")] = 1.04;
  s.mismatch.mass_scale[body("root_link")] = 0.97;
  s.mismatch.mass_scale[body("l_upper_leg")] = 1.03;
  s.mismatch.mass_scale[body("r_upper_leg")] = 0.98;
  s.mismatch.mass_scale[body("l_elbow_1")] = 1.05;
  s.mismatch.inertia_scale[body("chest")] = 1.1;
  const StandingResult r = run_standing(s);
  report("perturbed plant", r);
  expect_standing(r);
}

#if !defined(ICUB_STANDING_SHORT)
TEST(ICUB_STANDING_SUITE, UnsettledStartForReference) {
  // The start the settled placement replaces (see the file comment): reported, not asserted.
  Scenario s = standing_scenario();
  s.initial.settled = false;
  const StandingResult r = run_standing(s);
  report("unsettled start (reference)", r);
  EXPECT_FALSE(r.fallen);
}
#endif

}  // namespace
}  // namespace icub::sim
