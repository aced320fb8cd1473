// Stepping from two feet, closed around the simulator (in process, sensor noise on): a forward push
// that balancing alone falls at is recovered by a weight shift, an unload and a step; a lateral
// push, where the other foot cannot cross, is balanced alone, no step; no heap in the new phases.
// Judged from the simulator's truth.
#include <cstdio>

#include <gtest/gtest.h>

#include "model/centroidal.hpp"
#include "model/kinematics.hpp"
#include "sim/push.hpp"
#include "tests/tools/alloc_counter.hpp"
#include "tests/tools/balance_loop.hpp"

namespace icub::control {
namespace {

using testing::BalanceLoop;
using testing::BalanceLoopConfig;

struct Outcome {
  bool safe_stop = false;
  int steps = 0;
  model::Foot first_stance = model::Foot::kLeft;
  bool shifted = false;             // the step went through kShiftCom and kUnloadSwing
  double min_fz_N[2] = {1e9, 1e9};  // the feet's least true normal force after the push
  double final_speed_mps = 0.0;     // the true CoM speed at the end
  Phase final_phase = Phase::kStartup;
  std::size_t allocations = 0;  // from the push on
};

// Two-feet balance, a 0.1 s push on the chest at 2 s toward (dx, dy), 5 s more.
Outcome push_from_two_feet(double dx, double dy, double impulse_Ns, double step_time_s,
                           bool two_feet_steps) {
  BalanceLoop loop(BalanceLoopConfig{});
  StepConfig sc = loop.controller().config().step;
  sc.swing.step_time_s = step_time_s;
  sc.two_feet.enabled = two_feet_steps;
  EXPECT_TRUE(loop.controller().set_step_config(sc));
  Outcome o;
  model::Data truth;
  std::size_t before = 0;
  for (int k = 0; k < 7000; ++k) {
    if (k == 2000) {
      sim::Push p;
      p.direction_W = model::Vec3(dx, dy, 0.0).normalized();
      p.force_N = impulse_Ns / p.duration_s;
      p.start_s = loop.sim().state().time_s;
      EXPECT_TRUE(loop.sim().add_push(p));
      before = testing::allocations_on_this_thread();
    }
    loop.step();
    const Controller& c = loop.controller();
    if (c.phase() == Phase::kSafeStop) {
      o.safe_stop = true;
      break;
    }
    if (k < 2000) continue;
    if (c.phase() == Phase::kShiftCom || c.phase() == Phase::kUnloadSwing) {
      if (!o.shifted) o.first_stance = c.stance();
      o.shifted = true;
    }
    o.steps = c.diagnostics().step_index;
    double fz[2] = {0.0, 0.0};
    for (int i = 0; i < sim::kNumContacts; ++i)
      fz[i / 4] += loop.sim().state().contacts[i].force_W.z();
    for (int f = 0; f < 2; ++f) o.min_fz_N[f] = std::min(o.min_fz_N[f], fz[f]);
  }
  o.allocations = testing::allocations_on_this_thread() - before;
  model::forward_kinematics(loop.sim().model(), truth, loop.sim().state().q, loop.sim().state().v);
  model::center_of_mass(loop.sim().model(), truth);
  o.final_speed_mps = truth.v_WCom.head<2>().norm();
  o.final_phase = loop.controller().phase();
  return o;
}

TEST(TwoFeetStep, AForwardPushBalancingAloneFallsAtIsRecoveredByAStep) {
  // 14 N s forward at T 0.3 s (about 1.2 times balancing alone's largest on two feet).
  const Outcome alone = push_from_two_feet(1.0, 0.0, 14.0, 0.3, false);
  EXPECT_TRUE(alone.safe_stop);
  EXPECT_EQ(alone.steps, 0);
  const Outcome o = push_from_two_feet(1.0, 0.0, 14.0, 0.3, true);
  EXPECT_FALSE(o.safe_stop);
  EXPECT_TRUE(o.shifted);
  EXPECT_EQ(o.steps, 1);
  EXPECT_EQ(o.final_phase, Phase::kTwoFeetBalance);
  EXPECT_LT(o.final_speed_mps, 0.005);
  if (testing::kAllocationCountingAvailable) {
    EXPECT_EQ(o.allocations, 0u);
  }
}

TEST(TwoFeetStep, ALateralPushIsBalancedAloneWithoutAStep) {
  // Sideways the other foot cannot cross, and standing on the far foot the ICP cannot be shifted
  // over it: no step is worth taking, balancing alone keeps the robot up (13.2 N s: 0.75 of the
  // two-feet bound). Below 6 N s both feet keep load throughout.
  for (const double dy : {-1.0, 1.0}) {
    const Outcome o = push_from_two_feet(0.0, dy, 13.2, 0.55, true);
    EXPECT_FALSE(o.safe_stop) << dy;
    EXPECT_EQ(o.steps, 0) << dy;
    EXPECT_FALSE(o.shifted) << dy;
    EXPECT_EQ(o.final_phase, Phase::kTwoFeetBalance) << dy;
    EXPECT_LT(o.final_speed_mps, 0.005) << dy;
  }
  const Outcome small = push_from_two_feet(0.0, -1.0, 6.0, 0.55, true);
  EXPECT_GT(small.min_fz_N[0], 0.0);
  EXPECT_GT(small.min_fz_N[1], 0.0);
}

}  // namespace
}  // namespace icub::control
