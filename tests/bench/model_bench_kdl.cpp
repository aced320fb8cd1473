// KDL 1.5 on the same reduced model (tests/tools/oracle_models: a fixed-base tree under a
// massless dummy root). KDL has no floating base and no tree CRBA or ABA (ChainDynParam works
// on chains only), so only the RNEA (fixed base) and the kinematics (sole poses and Jacobians)
// have a KDL column.
#include <cmath>
#include <memory>
#include <vector>

#include <benchmark/benchmark.h>
#include <kdl/jacobian.hpp>
#include <kdl/treefksolverpos_recursive.hpp>
#include <kdl/treeidsolver_recursive_newton_euler.hpp>
#include <kdl/treejnttojacsolver.hpp>

#include "model/jacobian.hpp"
#include "model/kinematics.hpp"
#include "model/rnea.hpp"
#include "tests/bench/model_bench.hpp"
#include "tests/tools/oracle_models.hpp"

namespace icub::bench {
namespace {

// Our states' joint parts in KDL's joint order (locked joints, if any, at their values and at
// rest).
struct KdlSetup {
  testing::KdlModel kdl;
  std::vector<KDL::JntArray> q, qd, qdd;
};

KDL::JntArray joint_rates(const testing::KdlModel& kdl, const model::VelocityVector& v) {
  KDL::JntArray out(kdl.tree.getNrOfJoints());  // zero-initialised
  for (int j = 0; j < model::kNumJoints; ++j)
    out(kdl.joint[static_cast<std::size_t>(j)]) = v[6 + j];
  return out;
}

const KdlSetup& setup() {
  static const KdlSetup s = [] {
    KdlSetup out;
    out.kdl = testing::load_kdl_model(testing::reduced_urdf_path());
    for (const State& x : states()) {
      out.q.push_back(testing::kdl_joint_positions(out.kdl, x.q.tail<model::kNumJoints>()));
      out.qd.push_back(joint_rates(out.kdl, x.v));
      out.qdd.push_back(joint_rates(out.kdl, x.a));
    }
    return out;
  }();
  return s;
}

// Our state 0 with the base at the origin, at rest and not accelerating: then our joint
// torques are the fixed-base RNEA's, and our world frame is KDL's root frame.
State fixed_base_state0() {
  State x = states()[0];
  x.q.head<7>() << 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0;
  x.v.head<6>().setZero();
  x.a.head<6>().setZero();
  return x;
}

bool finite(const KDL::JntArray& x) { return x.data.allFinite(); }

// TreeIdSolver_RNE::CartToJnt(q, qdot, qdotdot, no external wrenches): joint torques of the
// FIXED-base tree (the root neither moves nor carries the 6 root rows). Not the same problem as
// our floating-base rnea, which also propagates the base motion and returns the root wrench.
void kdl_rnea_fixed_base(benchmark::State& st) {
  const KdlSetup& s = setup();
  KDL::TreeIdSolver_RNE solver(s.kdl.tree, KDL::Vector(0.0, 0.0, -9.81));
  const KDL::WrenchMap no_external;
  KDL::JntArray tau(s.kdl.tree.getNrOfJoints());
  {
    const State x = fixed_base_state0();
    KDL::JntArray q = testing::kdl_joint_positions(s.kdl, x.q.tail<model::kNumJoints>());
    if (solver.CartToJnt(q, joint_rates(s.kdl, x.v), joint_rates(s.kdl, x.a), no_external, tau) <
        0) {
      st.SkipWithError("TreeIdSolver_RNE failed");
      return;
    }
    auto data = std::make_unique<model::Data>();
    const model::VelocityVector& ours = model::rnea(model::icub_model(), *data, x.q, x.v, x.a);
    model::JointVector kdl_tau;
    for (int j = 0; j < model::kNumJoints; ++j)
      kdl_tau[j] = tau(s.kdl.joint[static_cast<std::size_t>(j)]);
    st.counters["rel_err"] = rel_err(kdl_tau, ours.tail<model::kNumJoints>());
  }
  std::size_t i = 0;
  int errors = 0;
  for (auto _ : st) {
    errors += solver.CartToJnt(s.q[i], s.qd[i], s.qdd[i], no_external, tau) < 0 ? 1 : 0;
    benchmark::DoNotOptimize(tau.data);
    benchmark::ClobberMemory();
    i = next_state(i);
  }
  if (errors != 0) st.SkipWithError("TreeIdSolver_RNE failed");
  if (!finite(tau)) st.SkipWithError("non-finite result");
}

// The kinematics analogue: TreeFkSolverPos_recursive::JntToCart for l_sole and r_sole +
// TreeJntToJacSolver::JntToJac for both (6 x 23, root axes, reference point at the sole). Each
// call walks from the root again; KDL has no CoM, CoM Jacobian nor centroidal momentum matrix,
// so this does less than our bundle.
void kdl_kinematics_bundle(benchmark::State& st) {
  const KdlSetup& s = setup();
  KDL::TreeFkSolverPos_recursive fk(s.kdl.tree);
  KDL::TreeJntToJacSolver jac(s.kdl.tree);
  const unsigned nj = s.kdl.tree.getNrOfJoints();
  KDL::Frame X_l, X_r;
  KDL::Jacobian J_l(nj), J_r(nj);
  {
    const State x = fixed_base_state0();
    const KDL::JntArray q = testing::kdl_joint_positions(s.kdl, x.q.tail<model::kNumJoints>());
    if (jac.JntToJac(q, J_l, "l_sole") < 0 || fk.JntToCart(q, X_l, "l_sole") < 0) {
      st.SkipWithError("KDL solver failed");
      return;
    }
    auto data = std::make_unique<model::Data>();
    model::forward_kinematics(model::icub_model(), *data, x.q);
    model::FrameJacobian J;
    model::frame_jacobian(model::icub_model(), *data, model::Frame::kLeftSole, J);
    Eigen::Matrix<double, 6, model::kNumJoints> kdl_J;
    for (int j = 0; j < model::kNumJoints; ++j)
      kdl_J.col(j) = J_l.data.col(s.kdl.joint[static_cast<std::size_t>(j)]);
    const double err_J = rel_err(kdl_J, J.rightCols<model::kNumJoints>());
    const double err_p =
        rel_err(testing::to_eigen(X_l.p), model::frame_pose(*data, model::Frame::kLeftSole).p);
    st.counters["rel_err"] = std::fmax(err_J, err_p);
  }
  std::size_t i = 0;
  int errors = 0;
  for (auto _ : st) {
    errors += fk.JntToCart(s.q[i], X_l, "l_sole") < 0 ? 1 : 0;
    errors += fk.JntToCart(s.q[i], X_r, "r_sole") < 0 ? 1 : 0;
    errors += jac.JntToJac(s.q[i], J_l, "l_sole") < 0 ? 1 : 0;
    errors += jac.JntToJac(s.q[i], J_r, "r_sole") < 0 ? 1 : 0;
    benchmark::DoNotOptimize(X_l);
    benchmark::DoNotOptimize(X_r);
    benchmark::DoNotOptimize(J_l.data);
    benchmark::DoNotOptimize(J_r.data);
    benchmark::ClobberMemory();
    i = next_state(i);
  }
  if (errors != 0) st.SkipWithError("KDL solver failed");
  if (!J_l.data.allFinite() || !J_r.data.allFinite()) st.SkipWithError("non-finite result");
}

}  // namespace

void register_kdl() {
  add("kdl/rnea_fixed_base", kdl_rnea_fixed_base);
  add("kdl/kinematics_bundle", kdl_kinematics_bundle);
}

}  // namespace icub::bench
