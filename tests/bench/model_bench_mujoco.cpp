// MuJoCo 2.2.2 chains equivalent to our algorithms (docs/design.md, targets), on the same reduced
// model with a free joint (tests/tools/oracle_models). Each iteration copies the state (qpos,
// qvel and, where used, qacc or qfrc_applied: about 120 doubles) from precomputed arrays into
// one mjData; that copy is timed with the chain (a few ns of several us).
#include <array>
#include <cmath>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "model/aba.hpp"
#include "model/centroidal.hpp"
#include "model/crba.hpp"
#include "model/kinematics.hpp"
#include "model/rnea.hpp"
#include "tests/bench/model_bench.hpp"
#include "tests/tools/oracle_models.hpp"

namespace icub::bench {
namespace {

constexpr int kNq = model::kNq;
constexpr int kNv = model::kNv;
using QposArray = std::array<mjtNum, kNq>;
using QvelArray = std::array<mjtNum, kNv>;
using MjVector = Eigen::Map<Eigen::Matrix<double, kNv, 1>>;

// The model and our states in MuJoCo's coordinates: qacc = T vdot, qfrc_applied = T tau.
struct MujocoSetup {
  testing::MujocoModel m;
  testing::MujocoLayout layout;
  std::vector<QposArray> qpos;
  std::vector<QvelArray> qvel, qacc, qfrc;
  int l_sole = -1, r_sole = -1, root = -1;  // body ids
};

const MujocoSetup& setup() {
  static const MujocoSetup s = [] {
    MujocoSetup out;
    out.m = testing::load_mujoco_model(testing::reduced_urdf_path());
    out.layout = testing::mujoco_layout(out.m.get());
    out.l_sole = mj_name2id(out.m.get(), mjOBJ_BODY, "l_sole");
    out.r_sole = mj_name2id(out.m.get(), mjOBJ_BODY, "r_sole");
    out.root = mj_name2id(out.m.get(), mjOBJ_BODY, "root_link");
    if (out.l_sole < 0 || out.r_sole < 0 || out.root < 0) {
      throw std::runtime_error("MuJoCo model: no body l_sole, r_sole or root_link");
    }
    testing::MujocoData d(mj_makeData(out.m.get()));
    for (const State& x : states()) {
      testing::to_mujoco_state(out.layout, x.q, x.v, d.get());
      const testing::VelocityMap T = testing::velocity_map(out.layout, x.q);
      QposArray qpos;
      QvelArray qvel, qacc, qfrc;
      std::memcpy(qpos.data(), d->qpos, sizeof qpos);
      std::memcpy(qvel.data(), d->qvel, sizeof qvel);
      MjVector(qacc.data()) = T * x.a;
      MjVector(qfrc.data()) = T * x.tau;
      out.qpos.push_back(qpos);
      out.qvel.push_back(qvel);
      out.qacc.push_back(qacc);
      out.qfrc.push_back(qfrc);
    }
    return out;
  }();
  return s;
}

// One mjData per benchmark, warmed by a full mj_forward.
testing::MujocoData make_data(const MujocoSetup& s) {
  testing::MujocoData d(mj_makeData(s.m.get()));
  std::memcpy(d->qpos, s.qpos[0].data(), sizeof(QposArray));
  std::memcpy(d->qvel, s.qvel[0].data(), sizeof(QvelArray));
  mj_forward(s.m.get(), d.get());
  return d;
}

void load_state(const MujocoSetup& s, std::size_t i, mjData* d) {
  std::memcpy(d->qpos, s.qpos[i].data(), sizeof(QposArray));
  std::memcpy(d->qvel, s.qvel[i].data(), sizeof(QvelArray));
}

bool finite(const mjtNum* x, int n) {
  for (int k = 0; k < n; ++k) {
    if (!std::isfinite(x[k])) return false;
  }
  return true;
}

// Setup-time comparison with our result on state 0, reported as the counter "rel_err" so that
// the table can flag a chain that does not compute what ours does (not a correctness test:
// tests/model/oracle does that).
void report_rel_err(benchmark::State& st, double err) {
  st.counters["rel_err"] = benchmark::Counter(err);
}

// --- RNEA -----------------------------------------------------------------------------------

// mj_kinematics + mj_comPos + mj_comVel + mj_rne: flg_acc = 0 gives the bias forces
// C(q, v) v + g(q) (the targets' chain, the primary RNEA column); flg_acc = 1 adds M(q) qacc,
// the full inverse dynamics that our rnea computes.
template <int kFlgAcc>
void mujoco_rne(benchmark::State& st) {
  const MujocoSetup& s = setup();
  const mjModel* m = s.m.get();
  testing::MujocoData d = make_data(s);
  QvelArray result{};
  {
    auto data = std::make_unique<model::Data>();
    const State& x = states()[0];
    load_state(s, 0, d.get());
    std::memcpy(d->qacc, s.qacc[0].data(), sizeof(QvelArray));
    mj_kinematics(m, d.get());
    mj_comPos(m, d.get());
    mj_comVel(m, d.get());
    mj_rne(m, d.get(), kFlgAcc, result.data());
    const testing::VelocityMap T = testing::velocity_map(s.layout, x.q);
    const model::VelocityVector ours =
        kFlgAcc != 0 ? model::rnea(model::icub_model(), *data, x.q, x.v, x.a)
                     : model::nonlinear_effects(model::icub_model(), *data, x.q, x.v);
    report_rel_err(st, rel_err(T.transpose() * MjVector(result.data()), ours));
  }
  std::size_t i = 0;
  for (auto _ : st) {
    load_state(s, i, d.get());
    if constexpr (kFlgAcc != 0) std::memcpy(d->qacc, s.qacc[i].data(), sizeof(QvelArray));
    mj_kinematics(m, d.get());
    mj_comPos(m, d.get());
    mj_comVel(m, d.get());
    mj_rne(m, d.get(), kFlgAcc, result.data());
    benchmark::DoNotOptimize(result);
    benchmark::ClobberMemory();
    i = next_state(i);
  }
  if (!finite(result.data(), kNv)) st.SkipWithError("non-finite result");
}

// --- CRBA -----------------------------------------------------------------------------------

// mj_kinematics + mj_comPos + mj_crb: d->qM, MuJoCo's sparse lower triangle (ours is dense).
void mujoco_crba(benchmark::State& st) {
  const MujocoSetup& s = setup();
  const mjModel* m = s.m.get();
  testing::MujocoData d = make_data(s);
  {
    auto data = std::make_unique<model::Data>();
    const State& x = states()[0];
    load_state(s, 0, d.get());
    mj_kinematics(m, d.get());
    mj_comPos(m, d.get());
    mj_crb(m, d.get());
    const testing::VelocityMap T = testing::velocity_map(s.layout, x.q);
    const model::MassMatrix M_mixed = T.transpose() * testing::mujoco_mass_matrix(m, d.get()) * T;
    report_rel_err(st, rel_err(M_mixed, model::crba(model::icub_model(), *data, x.q)));
  }
  std::size_t i = 0;
  for (auto _ : st) {
    load_state(s, i, d.get());
    mj_kinematics(m, d.get());
    mj_comPos(m, d.get());
    mj_crb(m, d.get());
    benchmark::DoNotOptimize(d->qM);
    benchmark::ClobberMemory();
    i = next_state(i);
  }
  if (!finite(d->qM, m->nM)) st.SkipWithError("non-finite result");
}

// --- ABA ------------------------------------------------------------------------------------

// Smooth forward dynamics, the primary ABA column: mj_fwdPosition (kinematics, comPos,
// camlight, tendon, crb, factorM, collision, makeConstraint, transmission, projectConstraint;
// the model has no geoms, tendons, cameras, actuators or constraints) + mj_fwdVelocity
// (comVel, passive, referenceConstraint, rne(flg_acc = 0)) + mj_fwdActuation +
// mj_fwdAcceleration (qfrc_smooth, qacc_smooth = M^-1 qfrc_smooth by mj_solveM). No
// mj_fwdConstraint: there are no constraints, so qacc = qacc_smooth.
void mujoco_aba_smooth(benchmark::State& st) {
  const MujocoSetup& s = setup();
  const mjModel* m = s.m.get();
  testing::MujocoData d = make_data(s);
  const auto chain = [&](std::size_t k) {
    load_state(s, k, d.get());
    std::memcpy(d->qfrc_applied, s.qfrc[k].data(), sizeof(QvelArray));
    mj_fwdPosition(m, d.get());
    mj_fwdVelocity(m, d.get());
    mj_fwdActuation(m, d.get());
    mj_fwdAcceleration(m, d.get());
  };
  {
    auto data = std::make_unique<model::Data>();
    const State& x = states()[0];
    chain(0);
    const testing::VelocityMap T = testing::velocity_map(s.layout, x.q);
    report_rel_err(st, rel_err(T.transpose() * MjVector(d->qacc_smooth),
                               model::aba(model::icub_model(), *data, x.q, x.v, x.tau)));
  }
  std::size_t i = 0;
  for (auto _ : st) {
    chain(i);
    benchmark::DoNotOptimize(d->qacc_smooth);
    benchmark::ClobberMemory();
    i = next_state(i);
  }
  if (!finite(d->qacc_smooth, kNv)) st.SkipWithError("non-finite result");
}

// The same forward dynamics by the fewest MuJoCo calls (informational): mj_kinematics +
// mj_comPos + mj_crb + mj_factorM + mj_comVel + mj_rne(flg_acc = 0) + qfrc - bias + mj_solveM.
void mujoco_aba_minimal(benchmark::State& st) {
  const MujocoSetup& s = setup();
  const mjModel* m = s.m.get();
  testing::MujocoData d = make_data(s);
  QvelArray bias{}, rhs{}, qacc{};
  const auto chain = [&](std::size_t k) {
    load_state(s, k, d.get());
    mj_kinematics(m, d.get());
    mj_comPos(m, d.get());
    mj_crb(m, d.get());
    mj_factorM(m, d.get());
    mj_comVel(m, d.get());
    mj_rne(m, d.get(), 0, bias.data());
    mju_sub(rhs.data(), s.qfrc[k].data(), bias.data(), kNv);
    mj_solveM(m, d.get(), qacc.data(), rhs.data(), 1);
  };
  {
    auto data = std::make_unique<model::Data>();
    const State& x = states()[0];
    chain(0);
    const testing::VelocityMap T = testing::velocity_map(s.layout, x.q);
    report_rel_err(st, rel_err(T.transpose() * MjVector(qacc.data()),
                               model::aba(model::icub_model(), *data, x.q, x.v, x.tau)));
  }
  std::size_t i = 0;
  for (auto _ : st) {
    chain(i);
    benchmark::DoNotOptimize(qacc);
    benchmark::ClobberMemory();
    i = next_state(i);
  }
  if (!finite(qacc.data(), kNv)) st.SkipWithError("non-finite result");
}

// --- Kinematics bundle ----------------------------------------------------------------------

// The targets' chain (primary): mj_kinematics + mj_comPos (subtree CoMs, cdof) + mj_comVel +
// mj_subtreeVel (subtree linear velocity and angular momentum). It computes the CoM and the
// momentum, not the Jacobians nor the centroidal momentum matrix.
void mujoco_kinematics_bundle(benchmark::State& st) {
  const MujocoSetup& s = setup();
  const mjModel* m = s.m.get();
  testing::MujocoData d = make_data(s);
  {
    auto data = std::make_unique<model::Data>();
    load_state(s, 0, d.get());
    mj_kinematics(m, d.get());
    mj_comPos(m, d.get());
    model::forward_kinematics(model::icub_model(), *data, states()[0].q);
    model::center_of_mass(model::icub_model(), *data);
    report_rel_err(
        st, rel_err(Eigen::Map<const Eigen::Vector3d>(d->subtree_com + 3 * s.root), data->p_WCom));
  }
  std::size_t i = 0;
  for (auto _ : st) {
    load_state(s, i, d.get());
    mj_kinematics(m, d.get());
    mj_comPos(m, d.get());
    mj_comVel(m, d.get());
    mj_subtreeVel(m, d.get());
    benchmark::DoNotOptimize(d->subtree_com);
    benchmark::DoNotOptimize(d->subtree_angmom);
    benchmark::ClobberMemory();
    i = next_state(i);
  }
  if (!finite(d->subtree_angmom, 3 * m->nbody) || !finite(d->subtree_com, 3 * m->nbody)) {
    st.SkipWithError("non-finite result");
  }
}

// The targets' chain + the Jacobians (informational): + mj_jacBody(l_sole) + mj_jacBody(r_sole)
// (3 x nv translational and rotational each, dense) + mj_jacSubtreeCom(root_link) (CoM
// Jacobian). Still no centroidal momentum matrix (MuJoCo has no function for it).
void mujoco_kinematics_bundle_jacobians(benchmark::State& st) {
  const MujocoSetup& s = setup();
  const mjModel* m = s.m.get();
  testing::MujocoData d = make_data(s);
  std::array<mjtNum, 3 * kNv> jp_l{}, jr_l{}, jp_r{}, jr_r{}, jp_com{};
  {
    auto data = std::make_unique<model::Data>();
    load_state(s, 0, d.get());
    mj_kinematics(m, d.get());
    mj_comPos(m, d.get());
    mj_jacSubtreeCom(m, d.get(), jp_com.data(), s.root);
    model::forward_kinematics(model::icub_model(), *data, states()[0].q);
    model::centroidal_map(model::icub_model(), *data);
    const testing::VelocityMap T = testing::velocity_map(s.layout, states()[0].q);
    const Eigen::Matrix<double, 3, kNv> J_com =
        Eigen::Map<const Eigen::Matrix<double, 3, kNv, Eigen::RowMajor>>(jp_com.data()) * T;
    report_rel_err(st, rel_err(J_com, data->J_WCom));
  }
  std::size_t i = 0;
  for (auto _ : st) {
    load_state(s, i, d.get());
    mj_kinematics(m, d.get());
    mj_comPos(m, d.get());
    mj_comVel(m, d.get());
    mj_subtreeVel(m, d.get());
    mj_jacBody(m, d.get(), jp_l.data(), jr_l.data(), s.l_sole);
    mj_jacBody(m, d.get(), jp_r.data(), jr_r.data(), s.r_sole);
    mj_jacSubtreeCom(m, d.get(), jp_com.data(), s.root);
    benchmark::DoNotOptimize(jp_l);
    benchmark::DoNotOptimize(jr_l);
    benchmark::DoNotOptimize(jp_r);
    benchmark::DoNotOptimize(jr_r);
    benchmark::DoNotOptimize(jp_com);
    benchmark::ClobberMemory();
    i = next_state(i);
  }
  if (!finite(jr_l.data(), 3 * kNv) || !finite(jr_r.data(), 3 * kNv) ||
      !finite(jp_com.data(), 3 * kNv)) {
    st.SkipWithError("non-finite result");
  }
}

}  // namespace

void register_mujoco() {
  add("mujoco/rnea_bias", mujoco_rne<0>);
  add("mujoco/rnea_full", mujoco_rne<1>);
  add("mujoco/crba", mujoco_crba);
  add("mujoco/aba_smooth_forward", mujoco_aba_smooth);
  add("mujoco/aba_minimal_chain", mujoco_aba_minimal);
  add("mujoco/kinematics_bundle", mujoco_kinematics_bundle);
  add("mujoco/kinematics_bundle_jacobians", mujoco_kinematics_bundle_jacobians);
}

}  // namespace icub::bench
