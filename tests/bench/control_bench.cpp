// control_bench: the momentum controller (control/), on realistic inputs.
//
// 1. The contact-wrench QP (control/qp_solver.hpp), one foot (6 variables, 12 rows) and two feet
// (12 variables, 24 rows), on a fixed set of synthetic problems (docs/design.md, targets: median
// <= 5 / 10 us, bounded iterations).
//
// The set: kScenarios random scenarios (foot geometry, yaw within +-0.3 rad and tilt within
// +-0.05 rad, CoM lever ~0.5 m, regulariser 1e-6..1e-4 on forces and 1e-6..1e-2 on moments, a
// wanted wrench around (0, 0, m g) with perturbations of tens of N and a few N m, an f_z upper
// bound on some feet) of kTicks consecutive 1 kHz ticks each, along which the wanted wrench and
// the feet's yaw vary slowly. One benchmark iteration solves the next problem of the set, in
// order: BM_Qp6/cold and BM_Qp12/cold start every solve cold (warm_start = false); the warm
// variants keep the solver's warm start, which carries over from tick to tick and jumps once per
// scenario. Counters: iterations and active rows per solve, averaged over the set.
//
// 2. One whole controller tick, Controller::update (balancing: median <= 30 us), and two of its
// stages, on SensorStates recorded from the controller balancing the simulated robot
// (tests/tools/balance_loop.hpp, default configs): kRequestTick ticks on two feet (the first
// 0.2 s are the estimator's start-up), then request_one_foot_balance() and the whole set-up
// sequence (CoM shift, unload, lift) and kOneFootTicks ticks on one foot. Windows of that
// recording, each replayed in order, tick by tick, through a copy of the object as it was at
// the window's first tick (the controller is stateful; the copy is made before timing, and again
// outside timing each time the window wraps):
//   two_feet  ticks [kTwoFeetWarmup, kRequestTick): two-feet balance, the 12-variable QP
//   unload    the right foot's normal force ramps to zero (two feet, f_max bound on the right)
//   lift      the right foot rises: one foot in contact, swing task
//   one_foot  the first kOneFootTicks ticks of one-foot balance, the 6-variable QP
//   step      after a lateral push on the chest (kPushImpulse_Ns): the swing to the capture point
//   touchdown the landed foot loads, the CoM goes to the middle of the feet
// BM_ControllerTickDistribution/stepping: every tick of step + touchdown timed alone (p50, p99,
// p99.9, max: the stepping budget, median <= 50 us, p99.9 <= 100 us).
// BM_ControllerTick/<window>: Controller::update (estimation, references, the contact-wrench QP,
// the whole-body torques, safety). BM_EstimatorUpdate/<window>: control::Estimator::update
// alone. BM_ContactWrenchProblem/<window>: ContactWrenchProblem::solve on the inputs the
// controller gave it (warm started as in the controller). Counters: window_ticks, and qp_iters
// (QP iterations per tick, averaged over the timed ticks) where there is a QP. The inputs are
// the simulator's, but the caches are the benchmark's: between two real ticks other work runs.
//
// Flags: the usual Google Benchmark ones, plus --icub_iterations=N (a fixed iteration count).
// The binary's own messages go to stderr (stdout is Google Benchmark's: --benchmark_list_tests).
// Before timing, every problem of the QP set is solved once and must be kOptimal, else the
// binary exits 1 (so the bench-smoke ctest checks the set). The recording is made on first use
// by a benchmark of part 2, and checked, else the binary exits 1: the sequence reaches one-foot
// balance without a fault, and a replay through a fresh controller gives the recorded torques
// bit for bit (the estimator and the wrench problem alone: their values inside the controller),
// as do copies of the windows' starting objects.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Geometry>
#include <benchmark/benchmark.h>

#include "control/contact_wrench_problem.hpp"
#include "control/controller.hpp"
#include "control/estimator.hpp"
#include "control/qp_solver.hpp"
#include "model/data.hpp"
#include "model/model.hpp"
#include "tests/bench/bench_flags.hpp"
#include "tests/bench/bench_main.hpp"
#include "tests/tools/balance_loop.hpp"

namespace icub::bench {
namespace {

using control::Controller;
using control::ControllerConfig;
using control::Phase;
using control::QpSolver;
using control::QpStatus;

long g_fixed_iterations = 0;  // --icub_iterations, 0: Google Benchmark decides

constexpr int kScenarios = 16;
constexpr int kTicks = 32;
constexpr double kMass = 33.0;
constexpr double kGravity = 9.81;
constexpr double kMu = 1.0 / 3.0;
constexpr double kFMin = 10.0;
constexpr double kInf = std::numeric_limits<double>::infinity();

template <int Feet>
struct Problem {
  using S = QpSolver<6 * Feet, 12 * Feet>;
  typename S::MatN H;
  typename S::VecN g;
  typename S::MatMN C;
  typename S::VecM b;
};

// One foot's 12 rows (friction pyramid, f_min, f_max, CoP rectangle x [-0.05, 0.10] and
// y [-0.02, 0.02], torsion 1/75) on its wrench (f, tau) in the contact frame.
template <class MatMN, class VecM>
void foot_rows(double f_max, MatMN& C, VecM& b, int row, int col) {
  // Row k: f_z's coefficient and b; its one other variable (offset in (f, tau), or -1) and that
  // variable's coefficient. E.g. row 6, -tau_y - x_max f_z <= 0: x_cop = -tau_y / f_z <= x_max.
  const double fz_and_b[12][2] = {{-kMu, 0},      {-kMu, 0},    {-kMu, 0},        {-kMu, 0},
                                  {-1.0, -kFMin}, {1.0, f_max}, {-0.10, 0},       {-0.05, 0},
                                  {-0.02, 0},     {-0.02, 0},   {-1.0 / 75.0, 0}, {-1.0 / 75.0, 0}};
  const int other_col[12] = {0, 0, 1, 1, -1, -1, 4, 4, 3, 3, 5, 5};
  const double other_val[12] = {1, -1, 1, -1, 0, 0, -1, 1, 1, -1, 1, -1};
  for (int k = 0; k < 12; ++k) {
    C.row(row + k).setZero();
    C(row + k, col + 2) = fz_and_b[k][0];
    if (other_col[k] >= 0) C(row + k, col + other_col[k]) = other_val[k];
    b(row + k) = fz_and_b[k][1];
  }
}

Eigen::Matrix3d skew(const Eigen::Vector3d& p) {
  Eigen::Matrix3d S;
  S << 0, -p.z(), p.y(), p.z(), 0, -p.x(), -p.y(), p.x(), 0;
  return S;
}

template <int Feet>
const std::vector<Problem<Feet>>& problems() {
  static const std::vector<Problem<Feet>> set = [] {
    std::mt19937_64 rng(0x51C0'0000u + Feet);
    auto uni = [&](double lo, double hi) {
      return std::uniform_real_distribution<double>(lo, hi)(rng);
    };
    auto logu = [&](double lo, double hi) { return std::exp(uni(std::log(lo), std::log(hi))); };
    std::vector<Problem<Feet>> out;
    for (int s = 0; s < kScenarios; ++s) {
      double yaw0[Feet], tilt_x[Feet], tilt_y[Feet], f_max[Feet];
      Eigen::Vector3d p[Feet];
      for (int k = 0; k < Feet; ++k) {
        const double side = Feet == 1 ? uni(-1.0, 1.0) : (k == 0 ? 1.0 : -1.0);
        yaw0[k] = uni(-0.3, 0.3);
        tilt_x[k] = uni(-0.05, 0.05);
        tilt_y[k] = uni(-0.05, 0.05);
        p[k] = Eigen::Vector3d(uni(-0.06, 0.06), 0.07 * side + uni(-0.02, 0.02), -uni(0.45, 0.55));
        f_max[k] = uni(0.0, 1.0) < 0.4 ? uni(1.05 * kFMin, 400.0) : kInf;
      }
      const double w_force = logu(1e-6, 1e-4);
      const double w_moment = logu(1e-6, 1e-2);
      Eigen::Matrix<double, 6, 1> r0, amp, freq;
      const double sf = logu(5.0, 60.0), sm = logu(0.5, 8.0);
      r0 << uni(-sf, sf), uni(-sf, sf), kMass * kGravity * uni(0.3, 1.3), uni(-sm, sm),
          uni(-sm, sm), uni(-sm, sm);
      amp << sf, sf, 30.0, sm, sm, sm;
      for (int i = 0; i < 6; ++i) freq(i) = uni(1.0, 12.0);  // rad/s
      for (int t = 0; t < kTicks; ++t) {
        const double time = 1e-3 * t;
        Eigen::Matrix<double, 6, 1> r;
        for (int i = 0; i < 6; ++i) r(i) = r0(i) + 0.5 * amp(i) * std::sin(freq(i) * time);
        Eigen::Matrix<double, 6, 6 * Feet> A;
        Problem<Feet> P;
        P.C.setZero();
        typename Problem<Feet>::S::VecN w;
        for (int k = 0; k < Feet; ++k) {
          const Eigen::Matrix3d R =
              (Eigen::AngleAxisd(yaw0[k] + 0.05 * std::sin(2.0 * time), Eigen::Vector3d::UnitZ()) *
               Eigen::AngleAxisd(tilt_y[k], Eigen::Vector3d::UnitY()) *
               Eigen::AngleAxisd(tilt_x[k], Eigen::Vector3d::UnitX()))
                  .toRotationMatrix();
          A.template block<3, 3>(0, 6 * k) = R;
          A.template block<3, 3>(0, 6 * k + 3).setZero();
          A.template block<3, 3>(3, 6 * k) = skew(p[k]) * R;
          A.template block<3, 3>(3, 6 * k + 3) = R;
          w.template segment<3>(6 * k).setConstant(w_force);
          w.template segment<3>(6 * k + 3).setConstant(w_moment);
          foot_rows(f_max[k], P.C, P.b, 12 * k, 6 * k);
        }
        P.H = 2.0 * (A.transpose() * A);
        P.H.diagonal() += 2.0 * w;
        P.H = (0.5 * (P.H + P.H.transpose())).eval();
        P.g = -2.0 * A.transpose() * r;
        out.push_back(P);
      }
    }
    return out;
  }();
  return set;
}

template <int Feet>
void BM_Qp(benchmark::State& state, bool warm) {
  using S = typename Problem<Feet>::S;
  const auto& set = problems<Feet>();
  typename S::Settings settings;
  settings.warm_start = warm;
  auto qp = std::make_unique<S>(settings);
  std::size_t k = 0;
  long iterations = 0, active = 0, solves = 0;
  for (auto _ : state) {
    const Problem<Feet>& P = set[k];
    const QpStatus status = qp->solve(P.H, P.g, P.C, P.b);
    benchmark::DoNotOptimize(status);
    benchmark::DoNotOptimize(qp->x().data());
    iterations += qp->iterations();
    active += qp->num_active();
    ++solves;
    if (++k == set.size()) k = 0;
  }
  state.counters["iters"] =
      static_cast<double>(iterations) / static_cast<double>(std::max(1L, solves));
  state.counters["active"] =
      static_cast<double>(active) / static_cast<double>(std::max(1L, solves));
}

// Every problem of the set is optimal, cold and warm, with the same optimum.
template <int Feet>
bool check_set(const char* name) {
  using S = typename Problem<Feet>::S;
  typename S::Settings cold_settings;
  cold_settings.warm_start = false;
  auto cold = std::make_unique<S>(cold_settings);
  auto warm = std::make_unique<S>();
  int max_iterations = 0;
  for (const Problem<Feet>& P : problems<Feet>()) {
    const QpStatus a = cold->solve(P.H, P.g, P.C, P.b);
    const QpStatus b = warm->solve(P.H, P.g, P.C, P.b);
    const double dx = (cold->x() - warm->x()).cwiseAbs().maxCoeff();
    if (a != QpStatus::kOptimal || b != QpStatus::kOptimal ||
        !(dx <= 1e-9 * (1.0 + cold->x().cwiseAbs().maxCoeff()))) {
      std::fprintf(stderr,
                   "control_bench: %s: a problem of the set is %s cold, %s warm (|dx| %g)\n", name,
                   control::qp_status_name(a), control::qp_status_name(b), dx);
      return false;
    }
    max_iterations = std::max(max_iterations, std::max(cold->iterations(), warm->iterations()));
  }
  std::fprintf(stderr, "control_bench: %s: %zu problems, all optimal, at most %d iterations\n",
               name, problems<Feet>().size(), max_iterations);
  return true;
}

// --- One controller tick, on a recorded balancing sequence ----------------------------------

constexpr std::size_t kTwoFeetWarmup = 300;      // ticks before the two-feet window (start-up: 200)
constexpr std::size_t kRequestTick = 1300;       // request_one_foot_balance() before this tick
constexpr std::size_t kOneFootTicks = 1000;      // recorded (and timed) on one foot
constexpr std::size_t kMaxSequenceTicks = 8000;  // from the request to one-foot balance
// Then a lateral push on the chest toward the right (the paper's experiment, 1.8 J0), the step
// and the recentring, recorded until two-feet balance has lasted kAfterStepTicks.
constexpr double kPushImpulse_Ns = 4.97;
constexpr std::size_t kAfterStepTicks = 200;
constexpr std::size_t kMaxStepTicks = 6000;

// The inputs of one ContactWrenchProblem::solve, as the controller gave them.
struct WrenchInputs {
  std::array<control::FootContact, 2> feet;
  model::Vec6 hdot_desired_W = model::Vec6::Zero();
  model::Vec3 p_WCom = model::Vec3::Zero();
  double mass_kg = 0.0;
};

// A window of the recording: the ticks [begin, end), timed, and each stateful object as it was
// before tick begin.
struct Window {
  const char* name = "";
  std::size_t begin = 0, end = 0;
  std::unique_ptr<Controller> controller;
  std::unique_ptr<control::Estimator> estimator;
  std::unique_ptr<control::ContactWrenchProblem> wrench_problem;
};

enum WindowId : int { kTwoFeet, kUnload, kLift, kOneFoot, kStep, kTouchdown, kNumWindows };
constexpr const char* kWindowNames[kNumWindows] = {"two_feet", "unload", "lift",
                                                   "one_foot", "step",   "touchdown"};

struct Recording {
  std::vector<control::SensorState> states;  // the state of tick k, as the controller got it
  std::vector<Phase> phases;                 // the controller's phase after tick k
  std::vector<model::JointVector> tau;       // its torques
  std::vector<WrenchInputs> wrench_inputs;
  std::array<Window, kNumWindows> windows;
};

[[noreturn]] void recording_failed(const char* what, std::size_t tick) {
  std::fprintf(stderr, "control_bench: recording: %s (tick %zu)\n", what, tick);
  std::exit(1);
}

bool same(const model::JointVector& a, const model::JointVector& b) {
  return std::memcmp(a.data(), b.data(), sizeof(double) * model::kNumJoints) == 0;
}

// The controller balancing the simulated robot (tests/tools/balance_loop.hpp): two feet, then
// the set-up sequence to one foot. Then a replay of the recorded states through a fresh
// controller, estimator and wrench problem, which must give the recorded results, taking each
// window's starting copies.
Recording record() {
  Recording rec;
  const model::Model& robot = model::icub_model();
  {
    auto loop = std::make_unique<testing::BalanceLoop>();
    std::size_t one_foot_begin = 0, push_tick = 0, after_step = 0;
    bool touched_down = false;
    for (std::size_t k = 0;; ++k) {
      if (k == kRequestTick) loop->controller().request_one_foot_balance();
      const control::Command& command = loop->step();
      const Controller& c = loop->controller();
      rec.states.push_back(loop->sensor_state());  // what this tick's update() got
      rec.phases.push_back(command.phase);
      rec.tau.push_back(command.tau_Nm);
      WrenchInputs in;
      in.feet = c.diagnostics().contacts;
      in.hdot_desired_W = c.diagnostics().hdot_desired_W;
      in.p_WCom = c.estimate().p_WCom;
      in.mass_kg = c.data().mass_kg;
      rec.wrench_inputs.push_back(in);
      if (command.phase == Phase::kSafeStop || command.faults != control::kFaultNone) {
        recording_failed("the controller faulted or stopped", k);
      }
      if (command.phase == Phase::kOneFootBalance && one_foot_begin == 0) one_foot_begin = k;
      if (one_foot_begin > 0 && k + 1 == one_foot_begin + kOneFootTicks) {
        sim::Push push;
        push.direction_W = -model::Vec3::UnitY();
        push.duration_s = 0.1;
        push.force_N = kPushImpulse_Ns / push.duration_s;
        push.start_s = loop->sim().state().time_s;
        if (!loop->sim().add_push(push)) recording_failed("the push was refused", k);
        push_tick = k;
      }
      if (command.phase == Phase::kTouchdown) touched_down = true;
      if (touched_down && command.phase == Phase::kTwoFeetBalance &&
          ++after_step == kAfterStepTicks)
        break;
      if (one_foot_begin == 0 && k > kRequestTick + kMaxSequenceTicks) {
        recording_failed("no one-foot balance", k);
      }
      if (push_tick > 0 && k > push_tick + kMaxStepTicks) recording_failed("no recovery step", k);
    }
  }
  const std::size_t n = rec.states.size();
  // Windows: two_feet by tick numbers, the others by phase.
  auto run_of = [&](Phase phase) {
    std::size_t b = 0;
    while (b < n && rec.phases[b] != phase) ++b;
    std::size_t e = b;
    while (e < n && rec.phases[e] == phase) ++e;
    if (b == e) recording_failed("a phase is missing", b);
    return std::pair{b, e};
  };
  const auto unload = run_of(Phase::kUnloadSwing);
  const auto lift = run_of(Phase::kLiftSwing);
  const auto one_foot = run_of(Phase::kOneFootBalance);
  const auto step = run_of(Phase::kStep);
  const auto touchdown = run_of(Phase::kTouchdown);
  const std::pair<std::size_t, std::size_t> ranges[kNumWindows] = {
      {kTwoFeetWarmup, kRequestTick}, unload, lift, one_foot, step, touchdown};
  for (int w = 0; w < kNumWindows; ++w) {
    rec.windows[w].name = kWindowNames[w];
    rec.windows[w].begin = ranges[w].first;
    rec.windows[w].end = ranges[w].second;
  }
  for (std::size_t k = kTwoFeetWarmup; k < kRequestTick; ++k) {
    if (rec.phases[k] != Phase::kTwoFeetBalance) recording_failed("not on two feet", k);
  }

  // The replay.
  const ControllerConfig config{};
  auto controller = std::make_unique<Controller>(robot, config);
  auto estimator = std::make_unique<control::Estimator>(robot, config.estimator);
  auto wrench_problem = std::make_unique<control::ContactWrenchProblem>(config.contact);
  auto data = std::make_unique<model::Data>();
  for (std::size_t k = 0; k < n; ++k) {
    if (k == kRequestTick) controller->request_one_foot_balance();
    for (Window& w : rec.windows) {
      if (k != w.begin) continue;
      w.controller = std::make_unique<Controller>(*controller);
      w.estimator = std::make_unique<control::Estimator>(*estimator);
      w.wrench_problem = std::make_unique<control::ContactWrenchProblem>(*wrench_problem);
    }
    const control::Command& command = controller->update(rec.states[k]);
    if (command.phase != rec.phases[k] || !same(command.tau_Nm, rec.tau[k])) {
      recording_failed("the replayed controller differs from the recorded one", k);
    }
    estimator->update(rec.states[k], *data);
    const control::EstimatedState& a = estimator->state();
    const control::EstimatedState& b = controller->estimate();
    if (std::memcmp(a.q.data(), b.q.data(), sizeof(double) * model::kNq) != 0 ||
        std::memcmp(a.v.data(), b.v.data(), sizeof(double) * model::kNv) != 0) {
      recording_failed("the estimator alone differs from the controller's", k);
    }
    const WrenchInputs& in = rec.wrench_inputs[k];
    const control::ContactWrenchSolution& sol =
        wrench_problem->solve(in.feet, in.hdot_desired_W, in.mass_kg, robot.gravity_W, in.p_WCom);
    const control::ContactWrenchSolution& ref = controller->diagnostics().wrenches;
    for (int f = 0; f < 2; ++f) {
      if (sol.status != ref.status ||
          std::memcmp(sol.w_C[f].data(), ref.w_C[f].data(), sizeof(double) * 6) != 0) {
        recording_failed("the wrench problem alone differs from the controller's", k);
      }
    }
  }
  // The benchmarks run copies of the windows' starting objects: they must replay alike.
  for (const Window& w : rec.windows) {
    auto c = std::make_unique<Controller>(*w.controller);
    auto e = std::make_unique<control::Estimator>(*w.estimator);
    auto p = std::make_unique<control::ContactWrenchProblem>(*w.wrench_problem);
    for (std::size_t k = w.begin; k < w.end; ++k) {
      const WrenchInputs& in = rec.wrench_inputs[k];
      e->update(rec.states[k], *data);
      const control::ContactWrenchSolution& sol =
          p->solve(in.feet, in.hdot_desired_W, in.mass_kg, robot.gravity_W, in.p_WCom);
      if (!same(c->update(rec.states[k]).tau_Nm, rec.tau[k]) ||
          std::memcmp(e->state().q.data(), c->estimate().q.data(), sizeof(double) * model::kNq) !=
              0 ||
          std::memcmp(sol.w_C[0].data(), c->diagnostics().wrenches.w_C[0].data(),
                      sizeof(double) * 6) != 0) {
        recording_failed("a copy of a window's starting object replays differently", k);
      }
    }
  }
  std::fprintf(stderr, "control_bench: recorded %zu ticks, replay identical; windows", n);
  for (const Window& w : rec.windows)
    std::fprintf(stderr, " %s [%zu, %zu)", w.name, w.begin, w.end);
  std::fputc('\n', stderr);
  return rec;
}

const Recording& recording() {
  static const Recording rec = record();
  return rec;
}

// Runs tick(object, k) for the window's ticks in order, wrapping to a fresh copy of the window's
// starting object (outside timing). Returns the number of ticks run.
template <class T, class Tick>
long replay(benchmark::State& st, const T& start, const Window& w, Tick tick) {
  auto object = std::make_unique<T>(start);
  std::size_t k = w.begin;
  long ticks = 0;
  for (auto _ : st) {
    if (k == w.end) {
      st.PauseTiming();
      object = std::make_unique<T>(start);
      k = w.begin;
      st.ResumeTiming();
    }
    tick(*object, k);
    ++k;
    ++ticks;
  }
  st.counters["window_ticks"] = static_cast<double>(w.end - w.begin);
  return ticks;
}

double per_tick(long sum, long ticks) {
  return static_cast<double>(sum) / static_cast<double>(std::max(1L, ticks));
}

void BM_ControllerTick(benchmark::State& st, int window) {
  const Recording& rec = recording();
  const Window& w = rec.windows[window];
  long qp_iterations = 0;
  const long ticks = replay(st, *w.controller, w, [&](Controller& c, std::size_t k) {
    const control::Command& command = c.update(rec.states[k]);
    benchmark::DoNotOptimize(command.tau_Nm.data());
    benchmark::ClobberMemory();
    qp_iterations += c.diagnostics().wrenches.iterations;
  });
  st.counters["qp_iters"] = per_tick(qp_iterations, ticks);
}

// The per-tick latency distribution over the step and touchdown windows together (the
// p99.9 while stepping): each benchmark iteration replays both windows once through fresh copies
// and times every tick with the steady clock; counters p50_us, p99_us, p999_us and max_us over
// all ticks of all iterations. A wall-clock report, never a pass/fail check.
void BM_ControllerTickDistribution(benchmark::State& st) {
  const Recording& rec = recording();
  const Window& a = rec.windows[kStep];
  const Window& b = rec.windows[kTouchdown];
  std::vector<double> us;
  us.reserve(1 << 20);
  for (auto _ : st) {
    st.PauseTiming();
    auto c = std::make_unique<Controller>(*a.controller);
    st.ResumeTiming();
    for (std::size_t k = a.begin; k < b.end; ++k) {
      const auto t0 = std::chrono::steady_clock::now();
      const control::Command& command = c->update(rec.states[k]);
      benchmark::DoNotOptimize(command.tau_Nm.data());
      benchmark::ClobberMemory();
      const auto t1 = std::chrono::steady_clock::now();
      if (us.size() < us.capacity()) {
        us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
      }
    }
  }
  std::sort(us.begin(), us.end());
  auto q = [&](double f) {
    return us.empty() ? 0.0
                      : us[std::min(us.size() - 1,
                                    static_cast<std::size_t>(f * static_cast<double>(us.size())))];
  };
  st.counters["ticks"] = static_cast<double>(us.size());
  st.counters["p50_us"] = q(0.5);
  st.counters["p99_us"] = q(0.99);
  st.counters["p999_us"] = q(0.999);
  st.counters["max_us"] = us.empty() ? 0.0 : us.back();
}

void BM_EstimatorUpdate(benchmark::State& st, int window) {
  const Recording& rec = recording();
  const Window& w = rec.windows[window];
  auto data = std::make_unique<model::Data>();
  replay(st, *w.estimator, w, [&](control::Estimator& e, std::size_t k) {
    e.update(rec.states[k], *data);
    benchmark::DoNotOptimize(e.state().q.data());
    benchmark::ClobberMemory();
  });
}

void BM_ContactWrenchProblem(benchmark::State& st, int window) {
  const Recording& rec = recording();
  const Window& w = rec.windows[window];
  const model::Vec3 gravity_W = model::icub_model().gravity_W;
  long qp_iterations = 0;
  const long ticks =
      replay(st, *w.wrench_problem, w, [&](control::ContactWrenchProblem& p, std::size_t k) {
        const WrenchInputs& in = rec.wrench_inputs[k];
        const control::ContactWrenchSolution& sol =
            p.solve(in.feet, in.hdot_desired_W, in.mass_kg, gravity_W, in.p_WCom);
        benchmark::DoNotOptimize(sol.w_C[0].data());
        benchmark::ClobberMemory();
        qp_iterations += sol.iterations;
      });
  st.counters["qp_iters"] = per_tick(qp_iterations, ticks);
}

// --icub_iterations=N (tests/bench/bench_flags.hpp).
bool parse_own_flags(int& argc, char** argv) {
  return strip_iterations_flag(argc, argv, g_fixed_iterations);
}

}  // namespace
}  // namespace icub::bench

int main(int argc, char** argv) {
  using namespace icub::bench;
  if (!parse_own_flags(argc, argv)) {
    std::fputs("control_bench: --icub_iterations wants a positive integer\n", stderr);
    return 2;
  }
  if (!check_set<1>("qp6") || !check_set<2>("qp12")) return 1;
  std::vector<benchmark::internal::Benchmark*> all = {
      benchmark::RegisterBenchmark("BM_Qp6/cold", BM_Qp<1>, false),
      benchmark::RegisterBenchmark("BM_Qp6/warm", BM_Qp<1>, true),
      benchmark::RegisterBenchmark("BM_Qp12/cold", BM_Qp<2>, false),
      benchmark::RegisterBenchmark("BM_Qp12/warm", BM_Qp<2>, true)};
  for (int w = 0; w < kNumWindows; ++w) {
    all.push_back(benchmark::RegisterBenchmark(
        ("BM_ControllerTick/" + std::string(kWindowNames[w])).c_str(), BM_ControllerTick, w));
  }
  all.push_back(benchmark::RegisterBenchmark("BM_ControllerTickDistribution/stepping",
                                             BM_ControllerTickDistribution));
  for (int w : {kTwoFeet, kOneFoot}) {
    all.push_back(benchmark::RegisterBenchmark(
        ("BM_EstimatorUpdate/" + std::string(kWindowNames[w])).c_str(), BM_EstimatorUpdate, w));
    all.push_back(benchmark::RegisterBenchmark(
        ("BM_ContactWrenchProblem/" + std::string(kWindowNames[w])).c_str(),
        BM_ContactWrenchProblem, w));
  }
  apply_common(all, g_fixed_iterations);
  add_build_context();
  return run_benchmarks(argc, argv);
}
