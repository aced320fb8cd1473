// Dense, fixed-size, allocation-free strictly convex QP solver: the contact-wrench
// problem of the momentum controller (docs/design.md, one tick, step 5) and any other small QP of
// the tick. Header-only template: QpSolver<N, M> for N variables and M inequality rows.
//
// Problem:
//   minimise    1/2 x^T H x + g^T x
//   subject to  C x <= b                    (row i with b(i) == +infinity is ignored)
// Dimensions: H N x N, symmetric positive definite (only its lower triangle is factorised, after
// checking |H - H^T| <= 1e-10 max|H|); g N; C M x N; b M. No equality rows: write an equality as
// two inequalities, or eliminate it (the solver detects linear dependence, so the two opposite
// rows are handled, but the multipliers then split between them arbitrarily).
//
// Method: the dual active-set method of Goldfarb and Idnani, "A numerically stable dual method
// for solving strictly convex quadratic programs", Math. Programming 27 (1983). It starts from
// the unconstrained minimum x = -H^-1 g, which is dual feasible, and adds one violated constraint
// at a time, dropping active ones whose multiplier would turn negative, so every iterate is the
// optimum of the problem restricted to its active set (with multipliers >= 0) and only primal
// feasibility is missing until the end. Factorisations: the Cholesky factor H = L L^T (Eigen
// fixed-size LLT) gives J = L^-T; with the active normals N_A the solver keeps the QR-like
// factorisation J^T N_A = [R; 0] (R upper triangular, q x q), updated by Givens rotations applied
// to the columns of J when a constraint enters and to the rows of R (and again the columns of J)
// when one leaves. The primal step direction is z = J2 J2^T n and the dual one r = R^-1 J1^T n,
// with J = [J1 J2] split after the q active columns.
//
// Status meanings (QpStatus):
//   kOptimal         x() satisfies every row within the feasibility tolerance below; multipliers()
//                    >= 0, zero for rows not in the active set; H x + g + C^T lambda = 0 up to
//                    rounding.
//   kInfeasible      the constraints have no common point: a violated row p could not be added
//                    because the step in the dual was unbounded (its normal is a combination of
//                    the active normals with no multiplier that could decrease), i.e. a Farkas
//                    certificate. Also returned at once for a row with C_i = 0 and b(i) < 0.
//                    x() is the last iterate (finite, optimal for the active set reached).
//   kIterationLimit  Settings::max_iterations steps were taken without reaching primal
//                    feasibility. x() is the last iterate: dual feasible, i.e. x() and
//                    multipliers() satisfy H x + g + C^T lambda = 0 with lambda >= 0; a row being
//                    added when the cap hit may then carry a multiplier without being in the
//                    active set.
//   kInvalidInput    a non-finite entry in H, g or C, a NaN or -infinity in b, an H that is not
//                    symmetric, not positive definite, or numerically singular (a Cholesky pivot
//                    below 16 eps times the largest diagonal entry). x() = 0, multipliers() = 0,
//                    the active set is empty, objective() = 0.
// An iteration is one step of the method: a full step (a row enters the active set) or a partial
// step (an active row leaves). iterations() counts them for the last solve.
//
// Tolerances (rows are scaled internally to unit Euclidean norm, so the multipliers and the tests
// below do not depend on how a row is scaled; multipliers() are for the rows as given):
//   feasibility   row i counts as violated when
//                   (C_i x - b_i) / |C_i| > feasibility_tol * max(|b_i| / |C_i|, |x|_inf)
//                 a relative test in the units of x (default 1e-9: far above the rounding of
//                 C_i x, about 1e-15 relative, and far below any physical meaning for forces).
//   dependence    a row's normal counts as a combination of the active normals when the part of
//                 J^T n outside the active columns has norm <= 1e-12 |J|_F (|J|_F^2 = trace H^-1,
//                 invariant under the rotations), i.e. about 1e4 times the rounding of J^T n.
//   dual step     an active multiplier limits a partial step only if its rate r_j exceeds
//                 1e-12 max(1, |r|_inf) (r is dimensionless with unit rows); a multiplier that a
//                 step pushes below zero by less than that rounding is clamped to zero.
//
// Warm start (Settings::warm_start): the active set of the last kOptimal solve is remembered
// (reset_warm_start() forgets it). The next solve first adds, among the violated rows, only the
// remembered ones (most violated first), each as an ordinary Goldfarb-Idnani addition that may
// drop others and may later be dropped itself; when no remembered row is violated it continues
// with every row. Each step is a legal step of the method, so the optimum is the cold-start one
// (up to rounding: the steps differ). When the active set has not changed, the solve usually takes
// |A| steps and drops nothing; a cold start from the most violated row may add rows it later
// drops. Nothing is reused from the previous factorisation (H changes every tick anyway).
//
// Complexity: validation and factorisation O(N^3) once per solve (Cholesky, J = L^-T); each
// iteration O(M N) to find the most violated row and O(N^2) for the step and the Givens updates.
// A strictly convex QP ends after finitely many steps (the dual objective increases strictly
// unless a step has zero length); the iteration cap bounds the time in every case.
//
// Real time (docs/design.md, real-time rules): every member function is noexcept, allocates nothing
// (all storage is fixed-size Eigen matrices and std::arrays inside the object, a few kB: keep the
// solver as a member, not on a small stack), throws nothing, does no I/O.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>

#include <Eigen/Cholesky>
#include <Eigen/Core>

namespace icub::control {

enum class QpStatus : std::uint8_t { kOptimal, kInfeasible, kIterationLimit, kInvalidInput };

inline const char* qp_status_name(QpStatus status) noexcept {
  switch (status) {
    case QpStatus::kOptimal:
      return "optimal";
    case QpStatus::kInfeasible:
      return "infeasible";
    case QpStatus::kIterationLimit:
      return "iteration limit";
    case QpStatus::kInvalidInput:
      return "invalid input";
  }
  return "unknown";
}

template <int N, int M>
class QpSolver {
  static_assert(N >= 1 && M >= 1, "QpSolver needs at least one variable and one row");

 public:
  using VecN = Eigen::Matrix<double, N, 1>;
  using MatN = Eigen::Matrix<double, N, N>;
  using VecM = Eigen::Matrix<double, M, 1>;
  using MatMN = Eigen::Matrix<double, M, N>;

  struct Settings {
    // Steps (additions + drops) per solve; then kIterationLimit. A solve that ends in an active
    // set of size q without any drop takes q steps, so 3 (N + M) is a generous bound.
    int max_iterations = 3 * (N + M);
    // Add the rows of the last optimal active set first (see the header comment).
    bool warm_start = true;
    // Relative feasibility tolerance (see the header comment).
    double feasibility_tol = 1e-9;
  };

  QpSolver() noexcept : QpSolver(Settings{}) {}
  explicit QpSolver(const Settings& settings) noexcept : settings_(settings) { clear_outputs(); }

  const Settings& settings() const noexcept { return settings_; }

  // Solves the problem of the header comment. H must be symmetric positive definite.
  [[nodiscard]] QpStatus solve(const MatN& H, const VecN& g, const MatMN& C,
                               const VecM& b) noexcept {
    iterations_ = 0;
    q_ = 0;
    if (!valid_input(H, g, C, b)) return finish_invalid();
    double dep_tol = 0.0;
    if (!factorise(H, dep_tol)) return finish_invalid();
    if (!normalise_rows(C, b)) {
      x_ = -llt_.solve(g);
      return finish(QpStatus::kInfeasible, H, g, -1, 0.0);
    }
    for (int i = 0; i < M; ++i) in_active_[static_cast<std::size_t>(i)] = false;
    bool warm_phase = mark_warm_rows();

    x_ = -llt_.solve(g);  // the unconstrained minimum: dual feasible with A empty
    for (;;) {
      // Step 1: the most violated row (among the remembered ones during the warm phase).
      int p = most_violated(C, warm_phase);
      if (p < 0 && warm_phase) {
        warm_phase = false;
        p = most_violated(C, false);
      }
      if (p < 0) return finish(QpStatus::kOptimal, H, g, -1, 0.0);

      // Step 2: add p, with partial steps that drop active rows until a full step is possible.
      double u_p = 0.0;  // multiplier of p (unit-row scale)
      for (;;) {
        if (iterations_ >= settings_.max_iterations) {
          return finish(QpStatus::kIterationLimit, H, g, p, u_p);
        }
        bool dependent = false;
        double r_max = 0.0;
        const double d2_norm2 = step_directions(C, p, dep_tol, dependent, r_max);

        // Partial step length t1: the first active multiplier that reaches zero.
        double t1 = kInf;
        const int drop = first_blocking(r_max, t1);

        if (dependent) {
          // No primal step: the dual step is unbounded unless an active multiplier limits it.
          if (drop < 0) return finish(QpStatus::kInfeasible, H, g, p, u_p);
          step_multipliers(t1, u_p);
          drop_active(drop);
          ++iterations_;
          continue;
        }

        // Full step length t2: p becomes active.
        const double slack = bn_(p) - C.row(p).dot(x_) * inv_norm_(p);  // < 0: violated
        const double t2 = std::max(0.0, -slack / d2_norm2);
        if (t1 < t2) {
          x_ += t1 * z_;
          step_multipliers(t1, u_p);
          drop_active(drop);
          ++iterations_;
          continue;
        }
        x_ += t2 * z_;
        step_multipliers(t2, u_p);
        add_active(p, u_p);
        ++iterations_;
        break;
      }
    }
  }

  // Solution (N). See the status meanings for what it holds when the status is not kOptimal.
  const VecN& x() const noexcept { return x_; }
  // 1/2 x^T H x + g^T x at x().
  double objective() const noexcept { return objective_; }
  // Multipliers (M), for the rows as given: H x + g + C^T lambda = 0, lambda >= 0.
  const VecM& multipliers() const noexcept { return lambda_; }
  // Active set: num_active() rows, active(k) for k in [0, num_active()) are row indices, in the
  // order of the factorisation.
  int num_active() const noexcept { return q_; }
  int active(int k) const noexcept { return active_[static_cast<std::size_t>(k)]; }
  int iterations() const noexcept { return iterations_; }
  QpStatus status() const noexcept { return status_; }
  // Forget the remembered active set: the next solve starts cold.
  void reset_warm_start() noexcept { warm_count_ = 0; }

 private:
  static constexpr double kInf = std::numeric_limits<double>::infinity();
  static constexpr double kEps = std::numeric_limits<double>::epsilon();
  static constexpr double kDependenceTol = 1e-12;
  static constexpr double kDualRateTol = 1e-12;
  static constexpr double kSymmetryTol = 1e-10;
  static constexpr double kTinyNorm = 1e-300;

  bool valid_input(const MatN& H, const VecN& g, const MatMN& C, const VecM& b) const noexcept {
    if (!H.allFinite() || !g.allFinite() || !C.allFinite()) return false;
    for (int i = 0; i < M; ++i) {
      if (std::isnan(b(i)) || b(i) == -kInf) return false;
    }
    const double scale = H.cwiseAbs().maxCoeff();
    return (H - H.transpose()).cwiseAbs().maxCoeff() <= kSymmetryTol * scale;
  }

  // Cholesky H = L L^T and J = L^-T; false for an indefinite or numerically singular H.
  // dep_tol: below it a direction counts as dependent on the active rows.
  bool factorise(const MatN& H, double& dep_tol) noexcept {
    llt_.compute(H);
    if (llt_.info() != Eigen::Success) return false;
    const double max_diag_H = H.diagonal().maxCoeff();
    const double min_pivot = llt_.matrixLLT().diagonal().minCoeff();
    if (!(min_pivot > 0.0) || min_pivot * min_pivot <= 16.0 * kEps * max_diag_H) return false;
    J_.setIdentity();
    llt_.matrixU().solveInPlace(J_);  // L^T J = I
    dep_tol = kDependenceTol * J_.norm();
    return true;
  }

  // Unit rows: n_i = -C_i^T / |C_i| in the >= form n_i^T x >= -b_i / |C_i|. False at the first
  // row that no x satisfies (a zero row with b_i < 0).
  bool normalise_rows(const MatMN& C, const VecM& b) noexcept {
    for (int i = 0; i < M; ++i) {
      const double norm = C.row(i).norm();
      usable_[static_cast<std::size_t>(i)] = false;
      inv_norm_(i) = 0.0;
      bn_(i) = 0.0;
      if (b(i) == kInf) continue;
      if (!(norm > kTinyNorm)) {
        if (b(i) < 0.0) return false;  // 0 <= b(i) < 0: no x satisfies the row
        continue;
      }
      usable_[static_cast<std::size_t>(i)] = true;
      inv_norm_(i) = 1.0 / norm;
      bn_(i) = b(i) * inv_norm_(i);
    }
    return true;
  }

  // Warm-start candidates: the remembered active set's usable rows; true when there is one.
  bool mark_warm_rows() noexcept {
    bool any = false;
    for (int i = 0; i < M; ++i) in_warm_[static_cast<std::size_t>(i)] = false;
    if (settings_.warm_start) {
      for (int k = 0; k < warm_count_; ++k) {
        const int i = warm_[static_cast<std::size_t>(k)];
        if (usable_[static_cast<std::size_t>(i)]) {
          in_warm_[static_cast<std::size_t>(i)] = true;
          any = true;
        }
      }
    }
    return any;
  }

  // For row p: n_, d_ = J^T n, the primal direction z_ = J2 d2 (unless dependent) and the dual
  // direction r_ = R^-1 d1 (r_max its largest magnitude). Returns |d2|^2.
  double step_directions(const MatMN& C, int p, double dep_tol, bool& dependent,
                         double& r_max) noexcept {
    n_ = -C.row(p).transpose() * inv_norm_(p);
    d_.noalias() = J_.transpose() * n_;
    double d2_norm2 = 0.0;
    for (int j = q_; j < N; ++j) d2_norm2 += d_(j) * d_(j);
    dependent = d2_norm2 <= dep_tol * dep_tol;
    if (!dependent) {
      z_.setZero();
      for (int j = q_; j < N; ++j) z_ += d_(j) * J_.col(j);
    }
    r_max = 0.0;
    for (int i = q_ - 1; i >= 0; --i) {
      double s = d_(i);
      for (int k = i + 1; k < q_; ++k) s -= R_(i, k) * r_(k);
      r_(i) = s / R_(i, i);
      r_max = std::max(r_max, std::abs(r_(i)));
    }
    return d2_norm2;
  }

  // The active row whose multiplier reaches zero first along r_ (t1: the step length), or -1
  // (t1 unchanged).
  int first_blocking(double r_max, double& t1) const noexcept {
    const double r_tol = kDualRateTol * std::max(1.0, r_max);
    int drop = -1;
    for (int j = 0; j < q_; ++j) {
      if (r_(j) > r_tol) {
        const double t = u_[static_cast<std::size_t>(j)] / r_(j);
        if (t < t1) {
          t1 = t;
          drop = j;
        }
      }
    }
    return drop;
  }

  // The most violated usable row not in the active set, or -1 when all are satisfied.
  int most_violated(const MatMN& C, bool warm_only) noexcept {
    cx_.noalias() = C * x_;
    const double x_inf = x_.cwiseAbs().maxCoeff();
    int best = -1;
    double best_slack = 0.0;
    for (int i = 0; i < M; ++i) {
      const auto iu = static_cast<std::size_t>(i);
      if (!usable_[iu] || in_active_[iu] || (warm_only && !in_warm_[iu])) continue;
      const double slack = bn_(i) - cx_(i) * inv_norm_(i);
      const double tol = settings_.feasibility_tol * std::max(std::abs(bn_(i)), x_inf);
      if (slack < -tol && slack < best_slack) {
        best_slack = slack;
        best = i;
      }
    }
    return best;
  }

  // Dual step of length t: u_A -= t r, u_p += t (rounding below zero clamped).
  void step_multipliers(double t, double& u_p) noexcept {
    for (int j = 0; j < q_; ++j) {
      auto& u = u_[static_cast<std::size_t>(j)];
      u = std::max(0.0, u - t * r_(j));
    }
    u_p += t;
  }

  // Row p enters: rotate J's columns q..N-1 so that d = J^T n_p has zeros below position q, then
  // R's new column is d(0..q).
  void add_active(int p, double u_p) noexcept {
    for (int j = N - 1; j > q_; --j) {
      const double a = d_(j - 1);
      const double bb = d_(j);
      if (bb == 0.0) continue;
      const double h = std::sqrt(a * a + bb * bb);
      const double c = a / h;
      const double s = bb / h;
      d_(j - 1) = h;
      d_(j) = 0.0;
      rotate_columns(j - 1, j, c, s);
    }
    for (int i = 0; i <= q_; ++i) R_(i, q_) = d_(i);
    active_[static_cast<std::size_t>(q_)] = p;
    u_[static_cast<std::size_t>(q_)] = u_p;
    in_active_[static_cast<std::size_t>(p)] = true;
    ++q_;
  }

  // Active entry k leaves: shift R's later columns left and restore the triangle by Givens
  // rotations on rows (k, k+1), ..., applied to the same columns of J.
  void drop_active(int k) noexcept {
    in_active_[static_cast<std::size_t>(active_[static_cast<std::size_t>(k)])] = false;
    for (int j = k; j < q_ - 1; ++j) {
      for (int i = 0; i <= j + 1; ++i) R_(i, j) = R_(i, j + 1);
      active_[static_cast<std::size_t>(j)] = active_[static_cast<std::size_t>(j + 1)];
      u_[static_cast<std::size_t>(j)] = u_[static_cast<std::size_t>(j + 1)];
    }
    for (int j = k; j < q_ - 1; ++j) {
      const double a = R_(j, j);
      const double bb = R_(j + 1, j);
      if (bb == 0.0) continue;
      const double h = std::sqrt(a * a + bb * bb);
      const double c = a / h;
      const double s = bb / h;
      R_(j, j) = h;
      R_(j + 1, j) = 0.0;
      for (int col = j + 1; col < q_ - 1; ++col) {
        const double r0 = R_(j, col);
        const double r1 = R_(j + 1, col);
        R_(j, col) = c * r0 + s * r1;
        R_(j + 1, col) = c * r1 - s * r0;
      }
      rotate_columns(j, j + 1, c, s);
    }
    --q_;
  }

  // J(:, a) <- c J(:, a) + s J(:, b), J(:, b) <- c J(:, b) - s J(:, a).
  void rotate_columns(int a, int b, double c, double s) noexcept {
    tmp_ = J_.col(a);
    J_.col(a) = c * tmp_ + s * J_.col(b);
    J_.col(b) = c * J_.col(b) - s * tmp_;
  }

  // Outputs for a solve that reached x_ with the active set (and candidate p with multiplier
  // u_p, or p < 0).
  [[nodiscard]] QpStatus finish(QpStatus status, const MatN& H, const VecN& g, int p,
                                double u_p) noexcept {
    lambda_.setZero();
    for (int j = 0; j < q_; ++j) {
      const int i = active_[static_cast<std::size_t>(j)];
      lambda_(i) = u_[static_cast<std::size_t>(j)] * inv_norm_(i);
    }
    if (p >= 0) lambda_(p) = u_p * inv_norm_(p);
    objective_ = 0.5 * x_.dot(H * x_) + g.dot(x_);
    status_ = status;
    if (status == QpStatus::kOptimal) {
      for (int j = 0; j < q_; ++j)
        warm_[static_cast<std::size_t>(j)] = active_[static_cast<std::size_t>(j)];
      warm_count_ = q_;
    }
    return status;
  }

  [[nodiscard]] QpStatus finish_invalid() noexcept {
    clear_outputs();
    status_ = QpStatus::kInvalidInput;
    return status_;
  }

  void clear_outputs() noexcept {
    x_.setZero();
    lambda_.setZero();
    objective_ = 0.0;
    q_ = 0;
    status_ = QpStatus::kInvalidInput;
  }

  Settings settings_;
  Eigen::LLT<MatN> llt_;
  MatN J_ = MatN::Zero();  // L^-T times the accumulated rotations
  MatN R_ = MatN::Zero();  // upper triangular, leading q_ x q_ block used
  VecN x_;
  VecN n_;    // unit normal of the row being added (>= form)
  VecN d_;    // J^T n
  VecN z_;    // primal step direction
  VecN r_;    // dual step direction (leading q_ entries)
  VecN tmp_;  // column scratch for the rotations
  VecM lambda_;
  VecM cx_;                       // C x
  VecM inv_norm_;                 // 1 / |C_i|, 0 for ignored rows
  VecM bn_;                       // b_i / |C_i|
  std::array<int, N> active_{};   // row index of each active entry
  std::array<double, N> u_{};     // multiplier of each active entry (unit-row scale)
  std::array<bool, M> usable_{};  // finite b and a nonzero row
  std::array<bool, M> in_active_{};
  std::array<bool, M> in_warm_{};
  std::array<int, N> warm_{};  // active set of the last kOptimal solve
  int warm_count_ = 0;
  double objective_ = 0.0;
  int q_ = 0;
  int iterations_ = 0;
  QpStatus status_ = QpStatus::kInvalidInput;
};

}  // namespace icub::control
