// control/qp_solver.hpp against cvxopt on >= 10,000 contact-wrench and random problems (the
// solver's acceptance test).
//
// The batched check writes every problem to one file, runs tests/control/qp_cvxopt_check.py once
// (cvxopt 1.3's interior-point qp at 1e-12 tolerances), and for each problem cvxopt solves takes
// its active set, solves the equality-constrained KKT system on that set exactly (complete
// orthogonal decomposition, dynamic sizes: tests/ may use them) and requires our objective to
// match that exact objective, plus our own KKT conditions. Problems built infeasible must be
// 'primal infeasible' for cvxopt and kInfeasible for us.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <string>
#include <unistd.h>
#include <vector>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "control/qp_solver.hpp"
#include "tests/control/qp_test_problems.hpp"

#ifndef ICUB_PYTHON3
#define ICUB_PYTHON3 ""
#endif
#ifndef ICUB_QP_CVXOPT_SCRIPT
#error "ICUB_QP_CVXOPT_SCRIPT must name tests/control/qp_cvxopt_check.py"
#endif

namespace icub::control::qp_test {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct Solvers {
  QpSolver<6, 12> cold6{cold_settings<6, 12>()};
  QpSolver<12, 24> cold12{cold_settings<12, 24>()};
  QpSolver<6, 12> warm6;
  QpSolver<12, 24> warm12;

  template <int N, int M>
  static typename QpSolver<N, M>::Settings cold_settings() {
    typename QpSolver<N, M>::Settings s;
    s.warm_start = false;
    return s;
  }
  Ours cold(const Problem& P) { return P.n == 6 ? solve_with(cold6, P) : solve_with(cold12, P); }
  Ours warm(const Problem& P) { return P.n == 6 ? solve_with(warm6, P) : solve_with(warm12, P); }
};

// KKT measures of a solution, each relative to the scale of the terms it sums.
struct Kkt {
  double stationarity = 0.0;     // |H x + g + C^T l|_inf / |(|H||x| + |g| + |C^T||l|)|_inf
  double primal = 0.0;           // max_i (C_i x - b_i) / (|b_i| + |C_i||x|), over finite b_i
  double dual = 0.0;             // max(0, -min l)
  double complementarity = 0.0;  // max over l_i > 0 of |b_i - C_i x| / (|b_i| + |C_i||x|)
};

Kkt kkt(const Problem& P, const Eigen::VectorXd& x, const Eigen::VectorXd& l) {
  Kkt k;
  const Eigen::VectorXd res = P.H * x + P.g + P.C.transpose() * l;
  const Eigen::VectorXd scale =
      P.H.cwiseAbs() * x.cwiseAbs() + P.g.cwiseAbs() + P.C.transpose().cwiseAbs() * l.cwiseAbs();
  k.stationarity = res.cwiseAbs().maxCoeff() / std::max(scale.maxCoeff(), 1e-300);
  for (int i = 0; i < P.m; ++i) {
    if (!std::isfinite(P.b(i))) continue;
    const double s = std::abs(P.b(i)) + P.C.row(i).cwiseAbs().dot(x.cwiseAbs()) + 1e-300;
    const double v = P.C.row(i).dot(x) - P.b(i);
    k.primal = std::max(k.primal, v / s);
    if (l(i) > 0.0) k.complementarity = std::max(k.complementarity, std::abs(v) / s);
  }
  k.dual = std::max(0.0, -l.minCoeff());
  return k;
}

// The exact optimum on a given active set: [H C_A^T; C_A 0] [x; l] = [-g; b_A], solved by a
// complete orthogonal decomposition (dependent active rows with consistent b are fine).
double exact_objective(const Problem& P, const std::vector<int>& act, Eigen::VectorXd& x,
                       double& kkt_residual) {
  const int n = P.n;
  const int k = static_cast<int>(act.size());
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(n + k, n + k);
  Eigen::VectorXd rhs(n + k);
  K.topLeftCorner(n, n) = P.H;
  rhs.head(n) = -P.g;
  for (int j = 0; j < k; ++j) {
    const int i = act[static_cast<std::size_t>(j)];
    K.block(0, n + j, n, 1) = P.C.row(i).transpose();
    K.block(n + j, 0, 1, n) = P.C.row(i);
    rhs(n + j) = P.b(i);
  }
  const Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod(K);
  const Eigen::VectorXd sol = cod.solve(rhs);
  kkt_residual = (K * sol - rhs).cwiseAbs().maxCoeff() /
                 std::max(1.0, (K.cwiseAbs() * sol.cwiseAbs() + rhs.cwiseAbs()).maxCoeff());
  x = sol.head(n);
  return 0.5 * x.dot(P.H * x) + P.g.dot(x);
}

// ---------------------------------------------------------------------------------------------
// The batched check against cvxopt.

void write_problems(const std::string& path, const std::vector<Problem>& problems) {
  std::vector<double> buf;
  buf.push_back(static_cast<double>(problems.size()));
  for (const Problem& P : problems) {
    buf.push_back(P.n);
    buf.push_back(P.m);
    for (int i = 0; i < P.n; ++i)
      for (int j = 0; j < P.n; ++j) buf.push_back(P.H(i, j));
    for (int i = 0; i < P.n; ++i) buf.push_back(P.g(i));
    for (int i = 0; i < P.m; ++i)
      for (int j = 0; j < P.n; ++j) buf.push_back(P.C(i, j));
    for (int i = 0; i < P.m; ++i) buf.push_back(P.b(i));
  }
  std::ofstream f(path, std::ios::binary);
  f.write(reinterpret_cast<const char*>(buf.data()),
          static_cast<std::streamsize>(buf.size() * sizeof(double)));
}

// cvxopt's answer for one problem (see qp_cvxopt_check.py).
struct Reference {
  // 0 optimal, 1 infeasible (phase-1 LP), 3 converged 'unknown', 4 feasible (phase-1 LP) but qp
  // failed, 5 failed
  int status = 5;
  int iterations = 0;
  double tolerance = 0.0;  // qp's abstol = reltol = feastol for this problem
  double objective = 0.0;
  double t_star = 0.0;       // phase-1 value (infeasible: > 0)
  double certificate = 0.0;  // Farkas certificate residual max |c^T y|, unit rows
  Eigen::VectorXd x, z;
  std::vector<int> active;
  bool solved() const { return status == 0 || status == 3; }
};

bool read_results(const std::string& path, const std::vector<Problem>& problems,
                  std::vector<Reference>& out) {
  std::ifstream f(path, std::ios::binary | std::ios::ate);
  if (!f) return false;
  const auto bytes = static_cast<std::size_t>(f.tellg());
  std::vector<double> buf(bytes / sizeof(double));
  f.seekg(0);
  f.read(reinterpret_cast<char*>(buf.data()),
         static_cast<std::streamsize>(buf.size() * sizeof(double)));
  std::size_t pos = 0;
  auto next = [&]() { return pos < buf.size() ? buf[pos++] : kNaN; };
  if (static_cast<std::size_t>(next()) != problems.size()) return false;
  for (const Problem& P : problems) {
    Reference r;
    r.status = static_cast<int>(next());
    r.iterations = static_cast<int>(next());
    r.tolerance = next();
    r.objective = next();
    r.t_star = next();
    r.certificate = next();
    r.x.resize(P.n);
    r.z.resize(P.m);
    for (int i = 0; i < P.n; ++i) r.x(i) = next();
    for (int i = 0; i < P.m; ++i) r.z(i) = next();
    for (int i = 0; i < P.m; ++i)
      if (next() != 0.0) r.active.push_back(i);
    out.push_back(std::move(r));
  }
  return pos == buf.size();
}

std::string quoted(const std::string& s) { return "'" + s + "'"; }

TEST(QpSolverBatch, AgreesWithCvxopt) {
  const std::string python = ICUB_PYTHON3;
  const std::string script = ICUB_QP_CVXOPT_SCRIPT;
  if (python.empty()) GTEST_SKIP() << "no Python 3 interpreter was found at configure time";
  if (std::system((quoted(python) + " " + quoted(script) + " --probe").c_str()) != 0) {
    GTEST_SKIP() << python << " cannot import numpy and cvxopt (Debian: python3-numpy, "
                 << "python3-cvxopt): the cvxopt comparison is skipped";
  }

  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<Problem> problems = batch_problems();
  const std::string dir = ::testing::TempDir();
  const std::string tag = std::to_string(static_cast<long>(::getpid()));  // parallel runs
  const std::string in = dir + "qp_cvxopt_problems_" + tag + ".bin";
  const std::string outp = dir + "qp_cvxopt_results_" + tag + ".bin";
  write_problems(in, problems);
  const auto t1 = std::chrono::steady_clock::now();
  const std::string cmd =
      quoted(python) + " " + quoted(script) + " " + quoted(in) + " " + quoted(outp);
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const auto t2 = std::chrono::steady_clock::now();
  std::vector<Reference> refs;
  ASSERT_TRUE(read_results(outp, problems, refs)) << "unreadable " << outp;
  if (std::getenv("ICUB_QP_KEEP_FILES") == nullptr) {  // set it to keep them for debugging
    std::remove(in.c_str());
    std::remove(outp.c_str());
  }

  // Tolerances. Objective: relative 1e-8 plus an absolute 1e-9; the objectives' terms are at most
  // ~2e5 here (|r|^2 of the contact problems), so their rounding is ~1e-10 absolute at worst and
  // the floor only matters for objectives near zero.
  constexpr double kObjRel = 1e-8;
  constexpr double kObjAbs = 1e-9;
  constexpr double kKktTol = 1e-9;   // each measure of struct Kkt
  constexpr double kWarmTol = 1e-9;  // |x_warm - x_cold|_inf / (1 + |x|_inf)

  Solvers solvers;
  int optimal = 0, infeasible = 0, ref_unknown = 0, ref_loosened = 0, ref_failed = 0, failures = 0,
      active_mismatch = 0;
  double max_obj_err = 0.0, max_obj_rel = 0.0, max_stat = 0.0, max_primal = 0.0, max_comp = 0.0,
         max_dual = 0.0, max_warm = 0.0, max_x_err = 0.0, max_exact_res = 0.0,
         max_exact_primal = 0.0, max_ref_err = 0.0, max_cert = 0.0, min_t_star = kInf,
         max_mismatch_mult = 0.0, max_mismatch_slack = 0.0;
  long iters_cold = 0, iters_warm = 0, ref_iters = 0;
  int max_iters = 0;
  auto fail = [&](std::size_t k, const std::string& what) {
    if (++failures <= 20)
      ADD_FAILURE() << "problem " << k << " (" << problems[k].kind << "): " << what;
  };
  for (std::size_t k = 0; k < problems.size(); ++k) {
    const Problem& P = problems[k];
    const Reference& ref = refs[k];
    const Ours o = solvers.cold(P);
    const Ours w = solvers.warm(P);
    iters_cold += o.iterations;
    iters_warm += w.iterations;
    max_iters = std::max(max_iters, std::max(o.iterations, w.iterations));
    if (!o.x.allFinite() || !std::isfinite(o.objective)) fail(k, "non-finite output");
    if (w.status != o.status) {
      fail(k, std::string("warm ") + qp_status_name(w.status) + " vs cold " +
                  qp_status_name(o.status));
    }
    // cvxopt's verdict must match the construction, and ours must match cvxopt's, both ways.
    if (ref.status == 1) {
      ++infeasible;
      max_cert = std::max(max_cert, ref.certificate);
      min_t_star = std::min(min_t_star, ref.t_star);
      if (P.feasible) fail(k, "cvxopt finds a problem built feasible infeasible");
      if (o.status != QpStatus::kInfeasible) {
        fail(k, std::string("cvxopt: infeasible, ours: ") + qp_status_name(o.status));
      }
      continue;
    }
    if (ref.status == 4) {
      // cvxopt's LP finds it feasible but its qp broke down or stalled: ours must still be
      // optimal, and is checked by its KKT conditions alone (sufficient for a convex QP).
      ++ref_failed;
      if (!P.feasible) fail(k, "cvxopt's phase-1 LP finds a problem built infeasible feasible");
      const Kkt kk = kkt(P, o.x, o.lambda);
      if (o.status != QpStatus::kOptimal || kk.stationarity > kKktTol || kk.primal > kKktTol ||
          kk.dual > 0.0 || kk.complementarity > kKktTol) {
        fail(k, std::string("feasible (cvxopt LP), cvxopt qp failed, ours: ") +
                    qp_status_name(o.status));
      }
      continue;
    }
    if (!ref.solved()) {
      fail(k, "cvxopt failed (status " + std::to_string(ref.status) + ")");
      continue;
    }
    ++optimal;
    ref_iters += ref.iterations;
    if (ref.status == 3) ++ref_unknown;
    if (ref.tolerance > 1e-12) ++ref_loosened;
    if (!P.feasible) fail(k, "cvxopt solves a problem built infeasible");
    if (o.status != QpStatus::kOptimal) {
      fail(k, std::string("cvxopt solved it, ours: ") + qp_status_name(o.status));
      continue;
    }
    Eigen::VectorXd x_exact;
    double exact_res = 0.0;
    const double f_exact = exact_objective(P, ref.active, x_exact, exact_res);
    max_exact_res = std::max(max_exact_res, exact_res);
    // The exact point must itself be feasible, else cvxopt's active set was wrong.
    const Kkt ke = kkt(P, x_exact, Eigen::VectorXd::Zero(P.m));
    max_exact_primal = std::max(max_exact_primal, ke.primal);
    if (ke.primal > 1e-9 || exact_res > 1e-12) {
      char buf[200];
      std::snprintf(buf, sizeof buf,
                    "the exact point on cvxopt's active set (%zu rows) violates a row by %.3g "
                    "(relative) or its KKT residual is %.3g",
                    ref.active.size(), ke.primal, exact_res);
      fail(k, buf);
      continue;
    }
    const double err = std::abs(o.objective - f_exact);
    max_obj_err = std::max(max_obj_err, err);
    max_obj_rel = std::max(max_obj_rel, err / std::max(std::abs(f_exact), 1e-300));
    max_ref_err =
        std::max(max_ref_err, std::abs(ref.objective - f_exact) / std::max(1.0, std::abs(f_exact)));
    if (err > kObjRel * std::abs(f_exact) + kObjAbs) {
      char buf[200];
      std::snprintf(buf, sizeof buf, "objective %.17g, exact %.17g on cvxopt's set (cvxopt %.17g)",
                    o.objective, f_exact, ref.objective);
      fail(k, buf);
    }
    max_x_err = std::max(
        max_x_err, (o.x - x_exact).cwiseAbs().maxCoeff() / (1.0 + x_exact.cwiseAbs().maxCoeff()));
    const Kkt kk = kkt(P, o.x, o.lambda);
    max_stat = std::max(max_stat, kk.stationarity);
    max_primal = std::max(max_primal, kk.primal);
    max_dual = std::max(max_dual, kk.dual);
    max_comp = std::max(max_comp, kk.complementarity);
    if (kk.stationarity > kKktTol || kk.primal > kKktTol || kk.dual > 0.0 ||
        kk.complementarity > kKktTol) {
      char buf[200];
      std::snprintf(buf, sizeof buf,
                    "KKT: stationarity %.3g primal %.3g dual %.3g complementarity %.3g",
                    kk.stationarity, kk.primal, kk.dual, kk.complementarity);
      fail(k, buf);
    }
    std::vector<int> ours_sorted = o.active;
    std::sort(ours_sorted.begin(), ours_sorted.end());
    if (ours_sorted != ref.active) {
      // Degenerate or weakly active rows may differ: counted, and measured. A row only we hold
      // active must have a tiny multiplier, a row only cvxopt's set holds a tiny slack of ours.
      ++active_mismatch;
      const double l_scale =
          (o.lambda.cwiseAbs().array() * P.C.rowwise().norm().array()).maxCoeff();
      for (int i = 0; i < P.m; ++i) {
        const bool in_ours = std::binary_search(ours_sorted.begin(), ours_sorted.end(), i);
        const bool in_ref = std::binary_search(ref.active.begin(), ref.active.end(), i);
        const double norm = P.C.row(i).norm();
        if (in_ours && !in_ref) {
          max_mismatch_mult =
              std::max(max_mismatch_mult, o.lambda(i) * norm / std::max(l_scale, 1e-300));
        }
        if (in_ref && !in_ours) {
          max_mismatch_slack = std::max(max_mismatch_slack, (P.b(i) - P.C.row(i).dot(o.x)) / norm /
                                                                (1.0 + o.x.cwiseAbs().maxCoeff()));
        }
      }
    }
    const double dw = (w.x - o.x).cwiseAbs().maxCoeff() / (1.0 + o.x.cwiseAbs().maxCoeff());
    max_warm = std::max(max_warm, dw);
    if (dw > kWarmTol) fail(k, "warm start differs from cold start by " + std::to_string(dw));
  }
  const auto t3 = std::chrono::steady_clock::now();
  auto secs = [](auto a, auto b) { return std::chrono::duration<double>(b - a).count(); };

  std::printf(
      "[qp-cvxopt] %zu problems: %d solved by cvxopt (%d of them 'unknown' but converged, "
      "%d at a looser tolerance), %d infeasible (phase-1 t* >= %.3g, certificate residual "
      "<= %.3g), %d feasible where cvxopt's qp failed (ours checked by KKT only)\n",
      problems.size(), optimal, ref_unknown, ref_loosened, infeasible, min_t_star, max_cert,
      ref_failed);
  std::printf(
      "[qp-cvxopt] objective vs exact KKT on cvxopt's active set: max abs %.3g, max rel %.3g "
      "(cvxopt's own: max rel %.3g)\n",
      max_obj_err, max_obj_rel, max_ref_err);
  std::printf(
      "[qp-cvxopt] our KKT: stationarity %.3g, primal %.3g, dual %.3g, complementarity %.3g\n",
      max_stat, max_primal, max_dual, max_comp);
  std::printf(
      "[qp-cvxopt] x vs exact: max %.3g (rel. to 1+|x|); exact point: KKT residual %.3g, "
      "violation %.3g\n",
      max_x_err, max_exact_res, max_exact_primal);
  std::printf(
      "[qp-cvxopt] active sets differing from cvxopt's: %d (our multiplier on rows only we "
      "hold: <= %.3g of the largest; our slack on rows only cvxopt holds: <= %.3g)\n",
      active_mismatch, max_mismatch_mult, max_mismatch_slack);
  std::printf(
      "[qp-cvxopt] iterations per problem: ours cold %.2f, warm chain %.2f, max %d; cvxopt qp "
      "%.1f; "
      "warm vs cold max |dx| %.3g\n",
      static_cast<double>(iters_cold) / static_cast<double>(problems.size()),
      static_cast<double>(iters_warm) / static_cast<double>(problems.size()), max_iters,
      static_cast<double>(ref_iters) / std::max(1, optimal), max_warm);
  std::printf("[qp-cvxopt] time: generate+write %.2f s, cvxopt %.2f s, check %.2f s\n",
              secs(t0, t1), secs(t1, t2), secs(t2, t3));
  RecordProperty("problems", static_cast<int>(problems.size()));
  RecordProperty("optimal", optimal);
  RecordProperty("infeasible", infeasible);
  RecordProperty("cvxopt_failed", ref_failed);
  RecordProperty("max_objective_rel_error", std::to_string(max_obj_rel));
  RecordProperty("max_stationarity", std::to_string(max_stat));
  EXPECT_GE(problems.size(), 10000u);
  EXPECT_EQ(failures, 0);
  EXPECT_LE(ref_failed, 10);  // cvxopt's breakdowns stay rare, else the check means little
}

}  // namespace
}  // namespace icub::control::qp_test
