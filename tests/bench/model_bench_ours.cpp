// Our algorithms (model/), one benchmark per row of the table plus nonlinear_effects.
#include <memory>

#include <benchmark/benchmark.h>

#include "model/aba.hpp"
#include "model/centroidal.hpp"
#include "model/crba.hpp"
#include "model/jacobian.hpp"
#include "model/kinematics.hpp"
#include "model/rnea.hpp"
#include "tests/bench/model_bench.hpp"

namespace icub::bench {
namespace {

using model::Frame;

void check_finite(benchmark::State& st, bool finite) {
  if (!finite) st.SkipWithError("non-finite result");
}

// rnea(q, v, vdot): generalised forces, floating base.
void ours_rnea(benchmark::State& st) {
  const model::Model& m = model::icub_model();
  auto data = std::make_unique<model::Data>();
  const States& s = states();
  std::size_t i = 0;
  for (auto _ : st) {
    const model::VelocityVector& tau = model::rnea(m, *data, s[i].q, s[i].v, s[i].a);
    benchmark::DoNotOptimize(tau);
    benchmark::ClobberMemory();
    i = next_state(i);
  }
  check_finite(st, data->tau.allFinite());
}

// nonlinear_effects(q, v) = rnea at vdot = 0: exactly what mj_rne(flg_acc = 0) computes.
void ours_nonlinear_effects(benchmark::State& st) {
  const model::Model& m = model::icub_model();
  auto data = std::make_unique<model::Data>();
  const States& s = states();
  std::size_t i = 0;
  for (auto _ : st) {
    const model::VelocityVector& nle = model::nonlinear_effects(m, *data, s[i].q, s[i].v);
    benchmark::DoNotOptimize(nle);
    benchmark::ClobberMemory();
    i = next_state(i);
  }
  check_finite(st, data->nle.allFinite());
}

// crba(q): dense symmetric mixed mass matrix (it computes its own placements).
void ours_crba(benchmark::State& st) {
  const model::Model& m = model::icub_model();
  auto data = std::make_unique<model::Data>();
  const States& s = states();
  std::size_t i = 0;
  for (auto _ : st) {
    const model::MassMatrix& M = model::crba(m, *data, s[i].q);
    benchmark::DoNotOptimize(M);
    benchmark::ClobberMemory();
    i = next_state(i);
  }
  check_finite(st, data->M.allFinite());
}

// aba(q, v, tau): forward dynamics, floating base.
void ours_aba(benchmark::State& st) {
  const model::Model& m = model::icub_model();
  auto data = std::make_unique<model::Data>();
  const States& s = states();
  std::size_t i = 0;
  for (auto _ : st) {
    const model::VelocityVector& ddq = model::aba(m, *data, s[i].q, s[i].v, s[i].tau);
    benchmark::DoNotOptimize(ddq);
    benchmark::ClobberMemory();
    i = next_state(i);
  }
  check_finite(st, data->ddq.allFinite());
}

// The kinematics bundle: forward_kinematics(q) + both sole Jacobians + centroidal_map (CoM,
// CoM Jacobian, centroidal momentum matrix).
void ours_kinematics_bundle(benchmark::State& st) {
  const model::Model& m = model::icub_model();
  auto data = std::make_unique<model::Data>();
  auto J_l = std::make_unique<model::FrameJacobian>();
  auto J_r = std::make_unique<model::FrameJacobian>();
  const States& s = states();
  std::size_t i = 0;
  for (auto _ : st) {
    model::forward_kinematics(m, *data, s[i].q);
    model::frame_jacobian(m, *data, Frame::kLeftSole, *J_l);
    model::frame_jacobian(m, *data, Frame::kRightSole, *J_r);
    model::centroidal_map(m, *data);
    benchmark::DoNotOptimize(*J_l);
    benchmark::DoNotOptimize(*J_r);
    benchmark::DoNotOptimize(data->A_G);
    benchmark::ClobberMemory();
    i = next_state(i);
  }
  check_finite(st, J_l->allFinite() && J_r->allFinite() && data->A_G.allFinite() &&
                       data->J_WCom.allFinite() && data->p_WCom.allFinite());
}

}  // namespace

void register_ours() {
  add("ours/rnea", ours_rnea);
  add("ours/nonlinear_effects", ours_nonlinear_effects);
  add("ours/crba", ours_crba);
  add("ours/aba", ours_aba);
  add("ours/kinematics_bundle", ours_kinematics_bundle);
}

}  // namespace icub::bench
