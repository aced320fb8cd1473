// Minimum-jerk filter for the CoM reference (paper III-C: the CoM from forward kinematics of the
// joint references, smoothed by a minimum-jerk filter). A third-order linear filter per component
// whose step response approximates the minimum-jerk profile of duration T (control/min_jerk.hpp):
// it starts with zero velocity and acceleration and its acceleration stays continuous when the
// input jumps, so the filtered reference can follow a reference that moves or jumps every tick.
//
// The filter is iCub ctrlLib's minJerkTrajGen (Pattacini et al., "An experimental evaluation of a
// novel minimum-jerk Cartesian controller for humanoid robots", IROS 2010; the coefficients are
// ctrlLib's, in minJerkTrajGen::compute (trajectoryGenerator.cpp) and minJerkVelCtrl::computeCoeffs
// (minJerkCtrl.cpp), tuned there for "90% of the steady-state value at t = T, transient
// extinguished for t >= 1.5 T"):
//   F(s) = a / (s^3 + c s^2 + b s + a),  a = 150.765868956161 / T^3, b = 84.9812819469538 / T^2,
//   c = 15.9669610709384 / T,
// i.e. x = (p, v, a), xdot = A x + B u with the companion matrix A = [0 1 0; 0 0 1; -a -b -c] and
// B = (0, 0, a). The denominator is (s + 5.32232/T)^3 to the coefficients' 15 digits: three equal
// first-order lags, critically damped (no overshoot), step response 1 - e^-x (1 + x + x^2 / 2),
// x = 5.32232 t / T, which is 0.900 at t = T. Being linear and time-invariant its response only
// approaches the input asymptotically: it lags the exact profile near T (0.9 instead of 1). ctrlLib
// integrates it with its own integrator; here it is discretised exactly for a zero-order-held
// input at construction: Ad = exp(A dt) (scaling and squaring of the Taylor series) and, since
// B = -A e1 for this companion form, Bd = (I - Ad) e1, so x_{k+1} = Ad x_k + Bd u_k matches the
// continuous system at the samples.
//
// Vec: a fixed-size Eigen column vector (e.g. Eigen::Vector3d for the CoM, world, m); each
// component is filtered alone. Construction may be at configure time; step() and reset() are
// noexcept, allocation-free, O(size).
#pragma once

#include <cmath>

#include <Eigen/Core>

namespace icub::control {

// Continuous-time coefficients of the filter for duration T (s): xdot = A x + B u.
struct MinJerkFilterCoefficients {
  static constexpr double kA = 150.765868956161;  // a T^3
  static constexpr double kB = 84.9812819469538;  // b T^2
  static constexpr double kC = 15.9669610709384;  // c T

  static Eigen::Matrix3d state_matrix(double duration_s) noexcept {
    const double T = duration_s;
    Eigen::Matrix3d A;
    A << 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, -kA / (T * T * T), -kB / (T * T), -kC / T;
    return A;
  }
  static Eigen::Vector3d input_matrix(double duration_s) noexcept {
    const double T = duration_s;
    return {0.0, 0.0, kA / (T * T * T)};
  }
};

// Filter output: position (the filtered value), its velocity and acceleration, per component.
template <class Vec>
struct MinJerkFilterOutput {
  Vec p = Vec::Zero();  // units of the input
  Vec v = Vec::Zero();  // units / s
  Vec a = Vec::Zero();  // units / s^2
};

// exp(M) of a small fixed-size matrix: scaling to |M|_1 <= 1/2, Taylor series to order 18 (term
// < 1e-22), then squaring. Accurate to a few ulps times the condition of the squarings.
template <int N>
Eigen::Matrix<double, N, N> matrix_exponential(const Eigen::Matrix<double, N, N>& M) noexcept {
  using Mat = Eigen::Matrix<double, N, N>;
  const double norm = M.cwiseAbs().colwise().sum().maxCoeff();
  int squarings = 0;
  if (norm > 0.5) squarings = static_cast<int>(std::ceil(std::log2(norm / 0.5)));
  const Mat S = M / std::ldexp(1.0, squarings);
  Mat E = Mat::Identity();
  Mat term = Mat::Identity();
  for (int k = 1; k <= 18; ++k) {
    term = (term * S) / static_cast<double>(k);
    E += term;
  }
  for (int k = 0; k < squarings; ++k) E = (E * E).eval();
  return E;
}

template <class Vec>
class MinJerkFilter {
  // SizeAtCompileTime is negative for a dynamic size.
  static_assert(Vec::ColsAtCompileTime == 1 && Vec::SizeAtCompileTime > 0,
                "MinJerkFilter wants a fixed-size Eigen column vector");

 public:
  using Output = MinJerkFilterOutput<Vec>;

  // duration_s: T, the duration of the minimum-jerk profile it approximates (s, > 0);
  // period_s: the step period (s, > 0). With a non-positive or non-finite value valid() is
  // false and step() passes its input through (zero velocity and acceleration).
  MinJerkFilter(double duration_s, double period_s) noexcept
      : duration_s_(duration_s), period_s_(period_s) {
    valid_ =
        std::isfinite(duration_s) && std::isfinite(period_s) && duration_s > 0.0 && period_s > 0.0;
    if (!valid_) return;
    // In the scaled state (p, v T, a T^2) the companion matrix is A0 / T with O(1) .. O(100)
    // entries: the exponential of the raw one (entries up to 150 / T^3) loses digits in the
    // squarings. Ad = D exp(A0 dt / T) D^-1, D = diag(1, 1/T, 1/T^2).
    const Eigen::Matrix3d A0 = MinJerkFilterCoefficients::state_matrix(1.0);
    const Eigen::Matrix3d E = matrix_exponential<3>(Eigen::Matrix3d(A0 * (period_s / duration_s)));
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) Ad_(i, j) = E(i, j) * std::pow(duration_s, j - i);
    }
    // B = -A e1 (the companion form), so Bd = int_0^dt e^{As} ds B = (I - Ad) e1: a unit DC gain.
    Bd_ = -Ad_.col(0);
    Bd_[0] += 1.0;
  }

  bool valid() const noexcept { return valid_; }
  double duration_s() const noexcept { return duration_s_; }
  double period_s() const noexcept { return period_s_; }
  // The discrete system x_{k+1} = Ad x_k + Bd u_k, x = (p, v, a) of one component.
  const Eigen::Matrix3d& Ad() const noexcept { return Ad_; }
  const Eigen::Vector3d& Bd() const noexcept { return Bd_; }

  // Sets the state; the held input becomes p (at rest there when v = a = 0). Non-finite values
  // are replaced by zero velocity / acceleration, or leave the position unchanged.
  void reset(const Vec& p, const Vec& v = Vec::Zero(), const Vec& a = Vec::Zero()) noexcept {
    if (p.allFinite()) out_.p = p;
    out_.v = v.allFinite() ? v : Vec::Zero();
    out_.a = a.allFinite() ? a : Vec::Zero();
    input_ = out_.p;
  }

  // Advances one period with the input u held over it and returns the state at the period's end.
  // A non-finite input is ignored (the last finite one is held).
  const Output& step(const Vec& u) noexcept {
    if (u.allFinite()) input_ = u;
    if (!valid_) {
      out_.p = input_;
      out_.v.setZero();
      out_.a.setZero();
      return out_;
    }
    // x_{k+1} = Ad x_k + Bd u = u e1 + Ad (x_k - u e1): written about the input, so that the
    // input is an exact fixed point (no steady-state error from rounding in Ad and Bd).
    const Vec e = out_.p - input_;
    const Vec p = Ad_(0, 0) * e + Ad_(0, 1) * out_.v + Ad_(0, 2) * out_.a + input_;
    const Vec v = Ad_(1, 0) * e + Ad_(1, 1) * out_.v + Ad_(1, 2) * out_.a;
    const Vec a = Ad_(2, 0) * e + Ad_(2, 1) * out_.v + Ad_(2, 2) * out_.a;
    out_.p = p;
    out_.v = v;
    out_.a = a;
    return out_;
  }

  const Output& output() const noexcept { return out_; }
  const Vec& input() const noexcept { return input_; }  // the input last held

 private:
  double duration_s_;
  double period_s_;
  bool valid_ = false;
  Eigen::Matrix3d Ad_ = Eigen::Matrix3d::Identity();
  Eigen::Vector3d Bd_ = Eigen::Vector3d::Zero();
  Output out_;
  Vec input_ = Vec::Zero();
};

}  // namespace icub::control
