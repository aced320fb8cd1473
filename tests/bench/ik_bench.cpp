// ik_bench: the stepping references' inverse kinematics (control/leg_ik.hpp; docs/design.md,
// targets: leg IK <= 20 us, the paper's took about 30 ms).
//
// The set: one step at 1 kHz, kTicks ticks. The robot stands at home (model/postures.hpp) with
// the left sole level; over the step the base (root_link) moves 5 cm toward the left foot and
// 2 cm down (a minimum-jerk blend) while the right sole swings 8 cm forward and 4 cm outward
// with a 4 cm apex (control/swing_trajectory.hpp) and turns 0.1 rad in yaw; the left sole stays.
// The CoM variant asks for the CoM of the same motion (the CoM of each tick's two-leg solution).
//
//   BM_LegIk/<start>       solve_leg, the right (swing) leg
//   BM_LegsIk/<start>      solve_legs, both legs: the 23-joint reference
//   BM_BaseForCom/<start>  solve_base_for_com: the base position for the CoM, both legs
// start: warm, from the previous tick's solution (as in the controller: the joints, and for the
// CoM variant the base position, of tick k - 1), or cold, from the home posture (and the
// standing base). One benchmark iteration solves the next tick of the set, in order; the starts
// are precomputed, so every iteration is independent. Counters: newton (Newton steps per leg
// solve) and for the CoM variant com_evals (leg solves + CoM evaluations per call), averaged
// over the set.
//
// Before timing every tick of the set is solved from both starts and must converge, else the
// binary exits 1 (the bench-smoke ctest checks it). Flags: the usual Google Benchmark ones, plus
// --icub_iterations=N (a fixed iteration count).
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <benchmark/benchmark.h>

#include "control/leg_ik.hpp"
#include "control/min_jerk.hpp"
#include "control/swing_trajectory.hpp"
#include "model/centroidal.hpp"
#include "model/kinematics.hpp"
#include "model/postures.hpp"
#include "tests/bench/bench_flags.hpp"
#include "tests/bench/bench_main.hpp"

namespace icub::bench {
namespace {

using control::BaseForComResult;
using control::LegIk;
using control::LegJointVector;
using model::Foot;
using model::JointVector;
using model::Se3;
using model::Vec3;

long g_fixed_iterations = 0;  // --icub_iterations, 0: Google Benchmark decides

constexpr int kTicks = 550;  // one 0.55 s step at 1 kHz
constexpr double kDt = 0.001;

struct Tick {
  Se3 X_WRoot;            // the base
  Se3 X_WLeft, X_WRight;  // the soles
  Vec3 p_WCom;            // the CoM of the two-leg solution
  JointVector q_prev;     // the previous tick's solution (warm start)
  Se3 X_WRoot_prev;       // the previous tick's base (warm start of the CoM variant)
};

struct Set {
  std::vector<Tick> ticks;
  JointVector home;
  Se3 X_WRoot_home;  // standing at home
};

model::ConfigVector configuration(const Se3& X_WRoot, const JointVector& q) {
  const Se3 X_WB0 = X_WRoot * model::icub_model().X_AF[model::index(model::Frame::kRoot)].inverse();
  model::ConfigVector c = model::neutral_configuration();
  Eigen::Quaterniond quat(X_WB0.R);
  quat.normalize();
  c.head<3>() = X_WB0.p;
  c.segment<4>(3) << quat.x(), quat.y(), quat.z(), quat.w();
  c.tail<model::kNumJoints>() = q;
  return c;
}

const Set& set() {
  static const Set s = [] {
    const model::Model& model = model::icub_model();
    Set out;
    out.home = model::home_posture_rad();
    model::Data data;
    // Standing at home: the left sole level, the soles' midpoint at the origin.
    model::forward_kinematics(model, data, configuration(Se3{}, out.home));
    const Se3 L = model::frame_pose(data, model::Frame::kLeftSole);
    const Se3 R = model::frame_pose(data, model::Frame::kRightSole);
    Se3 X_WRoot0;
    X_WRoot0.R = L.R.transpose();
    X_WRoot0.p = -(X_WRoot0.R * (0.5 * (L.p + R.p)));
    out.X_WRoot_home = X_WRoot0;
    const Se3 left = X_WRoot0 * L, right0 = X_WRoot0 * R;

    control::SwingTrajectory swing;
    const Vec3 target = right0.p + Vec3(0.06, -0.03, 0.0);
    swing.start(right0.p, target);
    const LegIk ik(model);
    JointVector q = out.home;
    Se3 X_prev = X_WRoot0;
    for (int k = 0; k < kTicks; ++k) {
      Tick t;
      const double blend = control::min_jerk((k + 1) * kDt, kTicks * kDt).s;
      t.X_WRoot = X_WRoot0;
      t.X_WRoot.p += blend * Vec3(0.0, 0.05, -0.03);
      t.X_WLeft = left;
      t.X_WRight.p = swing.advance(kDt, target).p;
      t.X_WRight.R = Eigen::AngleAxisd(0.1 * blend, Vec3::UnitZ()).toRotationMatrix() * right0.R;
      t.q_prev = q;
      t.X_WRoot_prev = X_prev;
      if (!ik.solve_legs(t.X_WRoot, t.X_WLeft, t.X_WRight, q, q).converged()) {
        std::fprintf(stderr, "ik_bench: tick %d of the step set does not converge\n", k);
        std::exit(1);
      }
      model::forward_kinematics(model, data, configuration(t.X_WRoot, q));
      model::center_of_mass(model, data);
      t.p_WCom = data.p_WCom;
      X_prev = t.X_WRoot;
      out.ticks.push_back(t);
    }
    return out;
  }();
  return s;
}

// Every tick from both starts must converge.
bool check_set() {
  const Set& s = set();
  LegIk ik(model::icub_model());
  for (bool warm : {true, false}) {
    for (std::size_t k = 0; k < s.ticks.size(); ++k) {
      const Tick& t = s.ticks[k];
      const JointVector& q0 = warm ? t.q_prev : s.home;
      JointVector q;
      LegJointVector q_leg = ik.leg_values(Foot::kRight, q0);
      const bool leg = ik.solve_leg(Foot::kRight, t.X_WRoot, t.X_WRight, q_leg).converged();
      const bool legs = ik.solve_legs(t.X_WRoot, t.X_WLeft, t.X_WRight, q0, q).converged();
      const bool com = ik.solve_base_for_com(t.p_WCom, warm ? t.X_WRoot_prev : s.X_WRoot_home,
                                             t.X_WLeft, t.X_WRight, q0, q)
                           .converged;
      if (!leg || !legs || !com) {
        std::fprintf(stderr, "ik_bench: tick %zu (%s) does not converge: leg %d legs %d com %d\n",
                     k, warm ? "warm" : "cold", leg, legs, com);
        return false;
      }
    }
  }
  return true;
}

void BM_LegIk(benchmark::State& state, bool warm) {
  const Set& s = set();
  const LegIk ik(model::icub_model());
  std::size_t k = 0;
  long newton = 0, solves = 0;
  for (auto _ : state) {
    const Tick& t = s.ticks[k];
    LegJointVector q_leg = ik.leg_values(Foot::kRight, warm ? t.q_prev : s.home);
    const control::LegIkResult r = ik.solve_leg(Foot::kRight, t.X_WRoot, t.X_WRight, q_leg);
    benchmark::DoNotOptimize(q_leg.data());
    newton += r.iterations;
    ++solves;
    if (++k == s.ticks.size()) k = 0;
  }
  state.counters["newton"] = static_cast<double>(newton) / static_cast<double>(solves);
}

void BM_LegsIk(benchmark::State& state, bool warm) {
  const Set& s = set();
  const LegIk ik(model::icub_model());
  std::size_t k = 0;
  long newton = 0, solves = 0;
  JointVector q;
  for (auto _ : state) {
    const Tick& t = s.ticks[k];
    const control::LegsIkResult r =
        ik.solve_legs(t.X_WRoot, t.X_WLeft, t.X_WRight, warm ? t.q_prev : s.home, q);
    benchmark::DoNotOptimize(q.data());
    newton += r.leg[0].iterations + r.leg[1].iterations;
    solves += 2;
    if (++k == s.ticks.size()) k = 0;
  }
  state.counters["newton"] = static_cast<double>(newton) / static_cast<double>(solves);
}

void BM_BaseForCom(benchmark::State& state, bool warm) {
  const Set& s = set();
  LegIk ik(model::icub_model());
  std::size_t k = 0;
  long newton = 0, leg_solves = 0, evals = 0, calls = 0;
  JointVector q;
  for (auto _ : state) {
    const Tick& t = s.ticks[k];
    const BaseForComResult r =
        ik.solve_base_for_com(t.p_WCom, warm ? t.X_WRoot_prev : s.X_WRoot_home, t.X_WLeft,
                              t.X_WRight, warm ? t.q_prev : s.home, q);
    benchmark::DoNotOptimize(q.data());
    // The counters see the last leg solve of each call only: newton is a lower bound there.
    newton += r.legs.leg[0].iterations + r.legs.leg[1].iterations;
    leg_solves += 2;
    evals += r.iterations;
    ++calls;
    if (++k == s.ticks.size()) k = 0;
  }
  state.counters["newton_last"] = static_cast<double>(newton) / static_cast<double>(leg_solves);
  state.counters["com_evals"] = static_cast<double>(evals) / static_cast<double>(calls);
}

}  // namespace
}  // namespace icub::bench

int main(int argc, char** argv) {
  using namespace icub::bench;
  if (!strip_iterations_flag(argc, argv, g_fixed_iterations)) {
    std::fputs("ik_bench: --icub_iterations wants a positive integer\n", stderr);
    return 2;
  }
  if (!check_set()) return 1;
  std::vector<benchmark::internal::Benchmark*> all;
  for (bool warm : {true, false}) {
    const std::string start = warm ? "warm" : "cold";
    all.push_back(benchmark::RegisterBenchmark(("BM_LegIk/" + start).c_str(), BM_LegIk, warm));
    all.push_back(benchmark::RegisterBenchmark(("BM_LegsIk/" + start).c_str(), BM_LegsIk, warm));
    all.push_back(
        benchmark::RegisterBenchmark(("BM_BaseForCom/" + start).c_str(), BM_BaseForCom, warm));
  }
  apply_common(all, g_fixed_iterations);
  add_build_context();
  return run_benchmarks(argc, argv);
}
