// control_bench: the contact-wrench QP of the momentum controller (control/qp_solver.hpp), one
// foot (6 variables, 12 rows) and two feet (12 variables, 24 rows), on a fixed set of realistic
// problems (DESIGN.md section 9: median <= 5 / 10 us, bounded iterations; issue [M3]).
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
// Flags: the usual Google Benchmark ones, plus --icub_iterations=N (a fixed iteration count).
// Before timing, every problem is solved once and must be kOptimal, else the binary exits 1
// (so the bench-smoke ctest checks the set).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <memory>
#include <random>
#include <vector>

#include <Eigen/Geometry>
#include <benchmark/benchmark.h>

#include "control/qp_solver.hpp"

namespace icub::bench {
namespace {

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
  std::printf("control_bench: %s: %zu problems, all optimal, at most %d iterations\n", name,
              problems<Feet>().size(), max_iterations);
  return true;
}

// Removes --icub_iterations=N from argv (Google Benchmark rejects unknown flags).
bool parse_own_flags(int& argc, char** argv) {
  constexpr const char* kFlag = "--icub_iterations=";
  int out = 1;
  for (int k = 1; k < argc; ++k) {
    if (std::strncmp(argv[k], kFlag, std::strlen(kFlag)) == 0) {
      char* end = nullptr;
      g_fixed_iterations = std::strtol(argv[k] + std::strlen(kFlag), &end, 10);
      if (end == nullptr || *end != '\0' || g_fixed_iterations <= 0) return false;
    } else {
      argv[out++] = argv[k];
    }
  }
  argc = out;
  argv[argc] = nullptr;
  return true;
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
  for (auto* b : {benchmark::RegisterBenchmark("BM_Qp6/cold", BM_Qp<1>, false),
                  benchmark::RegisterBenchmark("BM_Qp6/warm", BM_Qp<1>, true),
                  benchmark::RegisterBenchmark("BM_Qp12/cold", BM_Qp<2>, false),
                  benchmark::RegisterBenchmark("BM_Qp12/warm", BM_Qp<2>, true)}) {
    b->Unit(benchmark::kMicrosecond);
    if (g_fixed_iterations > 0) b->Iterations(g_fixed_iterations);
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 2;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
