// The contact-wrench problem of the momentum controller (paper eq. 5): the foot wrenches that best
// produce a desired rate of change of the centroidal momentum,
//   min_w |A w + m g - Hdot_d|^2_Wh + (w - w_ref)^T W_reg (w - w_ref)   s.t.  C w <= b,
// with one 6-vector w_i per foot in contact, expressed in that foot's contact frame C_i (the sole
// axes, origin on the contact plane below the sole origin). The constraints per foot (12 rows):
// friction pyramid (mu), unilateral normal force f_min <= f_z <= f_max, CoP inside the control
// rectangle and torsional friction. The regulariser makes the Hessian positive definite in double
// support, where A^T A (6 x 12) has rank 6, and picks the internal wrenches there: w_ref is a
// pure normal force per foot, the weight shared by where the CoM lies between the feet (see
// ContactWrenchProblem::solve), so the feet carry what statics says and their CoPs stay central
// instead of saturating to hold up a foot the CoM has left.
#pragma once

#include <array>
#include <limits>

#include "control/config_fields.hpp"
#include "control/qp_solver.hpp"
#include "model/foot_geometry.hpp"
#include "model/spatial.hpp"

namespace icub::control {

using Wrench = model::Vec6;  // (force N, moment N m)

struct ContactParameters {
  double friction_coefficient = 1.0 / 3.0;
  double torsional_coefficient = 1.0 / 75.0;  // |tau_z| <= this * f_z, m
  double min_normal_force_N = 10.0;
  // CoP bounds in the left sole frame (x forward, y left), m: smaller than the physical box; the
  // right foot's are their mirror image in y (model::for_foot).
  model::FootRectangle cop_rectangle{-0.05, 0.10, -0.02, 0.02};
  // Weights: momentum-rate error (linear N^-2, angular (N m)^-2) and regulariser on each foot's
  // force and moment components.
  double weight_linear = 1.0;
  double weight_angular = 1.0;
  double regularisation_force = 1e-4;
  double regularisation_moment = 1e-3;
};

// Cross-field rules (Controller's constructor): the sequence's CoM target and the step's margins
// inside cop_rectangle.
template <class V>
void visit(V& v, ContactParameters& c) {
  using namespace config;
  v.number("friction_coefficient", c.friction_coefficient, "the contacts' Coulomb friction",
           positive());
  v.number("torsional_coefficient", c.torsional_coefficient, "m, |tau_z| <= this * f_z",
           positive());
  v.number("min_normal_force_N", c.min_normal_force_N, "N, a loaded foot's least normal force",
           non_negative());
  v.section("cop_rectangle", c.cop_rectangle);
  v.number("weight_linear", c.weight_linear, "1/N^2, the momentum-rate error's linear weight",
           positive());
  v.number("weight_angular", c.weight_angular,
           "1/(N m)^2, the momentum-rate error's angular weight", positive());
  v.number("regularisation_force", c.regularisation_force,
           "the regulariser on each foot's force components", positive());
  v.number("regularisation_moment", c.regularisation_moment,
           "the regulariser on each foot's moment components", positive());
}

}  // namespace icub::control

// In model's namespace, where argument-dependent lookup finds it.
namespace icub::model {

// The CoP bounds in the sole frame (x forward, y left) around the sole origin.
template <class V>
void visit(V& v, FootRectangle& r) {
  using namespace config;
  v.number("x_min", r.x_min, "m, heel side", negative());
  v.number("x_max", r.x_max, "m, toe side", positive());
  v.number("y_min", r.y_min, "m, right side (the left foot's inner side)", negative());
  v.number("y_max", r.y_max, "m, left side (its outer side; mirrored for the right foot)",
           positive());
}

}  // namespace icub::model

namespace icub::control {

// One foot's contact this tick: its contact frame in world and its normal-force bounds.
struct FootContact {
  bool active = false;
  model::Mat3 R_WC = model::Mat3::Identity();  // contact frame axes in world (the sole's)
  model::Vec3 p_WC = model::Vec3::Zero();      // contact frame origin, world, m
  double f_min_N = 10.0;
  double f_max_N = std::numeric_limits<double>::infinity();
};

struct ContactWrenchSolution {
  QpStatus status = QpStatus::kInvalidInput;
  std::array<Wrench, 2> w_C{
      Wrench::Zero(),
      Wrench::Zero()};  // per foot, contact frame, about its origin (zero if inactive)
  std::array<Eigen::Vector2d, 2> cop_C{
      Eigen::Vector2d::Zero(),
      Eigen::Vector2d::Zero()};              // per foot CoP in the contact frame (x, y), m
  model::Vec6 hdot_W = model::Vec6::Zero();  // momentum rate the wrenches give, gravity included
  int iterations = 0;
  std::array<double, 2> reference_normal_force_N{0.0, 0.0};  // the regulariser's w_ref
};

// Rows of one foot's constraints C w <= b, w in the contact frame (the foot's CoP rectangle:
// model::for_foot); f_max = +inf drops that row.
void foot_wrench_constraints(const ContactParameters& params, model::Foot foot, double f_min_N,
                             double f_max_N, Eigen::Matrix<double, 12, 6>& C,
                             Eigen::Matrix<double, 12, 1>& b) noexcept;

// The 6 x 6 map from a contact-frame wrench to its contribution to the centroidal momentum rate
// (world axes, moment about the CoM).
model::Mat6 foot_momentum_map(const model::Mat3& R_WC, const model::Vec3& p_WC,
                              const model::Vec3& p_WCom) noexcept;

class ContactWrenchProblem {
 public:
  explicit ContactWrenchProblem(const ContactParameters& params) noexcept;

  // hdot_desired_W: desired momentum rate (linear N, angular N m about the CoM, world); mass_kg,
  // gravity_W and p_WCom of the robot. Uses the 6-variable QP with one active foot and the
  // 12-variable QP with two; none active returns kInvalidInput. With two, the regulariser's
  // reference gives the left foot the share s = clamp(((p_WCom - c_R) . (c_L - c_R)) / |c_L -
  // c_R|^2, 0, 1) of the weight, c the centres of the control rectangles. noexcept, no heap.
  const ContactWrenchSolution& solve(const std::array<FootContact, 2>& feet,
                                     const model::Vec6& hdot_desired_W, double mass_kg,
                                     const model::Vec3& gravity_W,
                                     const model::Vec3& p_WCom) noexcept;

  const ContactWrenchSolution& solution() const noexcept { return solution_; }
  const ContactParameters& parameters() const noexcept { return params_; }
  // Taken as given (runtime retuning, fault injection): contradictory bounds make the QP
  // infeasible, which solve() reports.
  void set_parameters(const ContactParameters& params) noexcept { params_ = params; }
  void reset_warm_start() noexcept;

 private:
  ContactParameters params_;
  QpSolver<6, 12> single_;
  QpSolver<12, 24> double_;
  ContactWrenchSolution solution_;
};

}  // namespace icub::control
