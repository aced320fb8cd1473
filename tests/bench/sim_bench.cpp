// sim_bench: the simulator stepping iCub standing on both feet (8 contacts) at the shipped
// sub-step, beside MuJoCo 2.2.2 stepping the same model with its own contacts at the same physics
// step, in the same run (docs/design.md, targets). See tests/bench/README.md;
// sim_bench_table.py prints the real-time factors.
//
// One benchmark iteration is one 1 ms controller period for both: a joint PD law with constant
// gravity-compensation feed-forward, then SimConfig::substeps physics steps (ours: step(); MuJoCo:
// that many mj_step at opt.timestep = the same physics step, qfrc_applied held). The law is the
// same for both and costs tens of ns: the timings are the simulators'.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <numbers>
#include <string>

#include <benchmark/benchmark.h>

#include "model/model.hpp"
#include "model/postures.hpp"
#include "sim/posture_hold.hpp"
#include "sim/simulator.hpp"
#include "tests/bench/bench_flags.hpp"
#include "tests/bench/bench_main.hpp"

#ifndef ICUB_BENCH_ORACLES
#error "ICUB_BENCH_ORACLES must be 0 or 1"
#endif
#if ICUB_BENCH_ORACLES
#include <stdexcept>

#include "model/foot_geometry.hpp"
#include "tests/tools/oracle_models.hpp"
#endif

namespace icub::bench {
namespace {

using model::JointVector;

long g_fixed_iterations = 0;  // --icub_iterations, 0: Google Benchmark decides

constexpr double kSettle_s = 1.0;        // simulated before timing
constexpr double kMaxBaseDrop_m = 0.02;  // after timing: still standing

// The standing scene both simulators start from: our simulator placed by reset_standing (soles
// flat on z = 0), and the PD law tau = tau_g + kp (q_ref - q) - kd qdot with tau_g the contact-
// consistent gravity compensation of sim::PostureHold at that configuration, held constant. The
// feed-forward does not follow the posture, so the joints' stiffness must beat gravity's toppling
// stiffness on its own (m g l_com = 33 kg 9.81 m/s^2 0.55 m = 180 N m/rad at the ankles):
// PostureHold's default 100 N m/rad per ankle lets the robot sink and fall within 10 s, 600 holds
// it.
struct Scene {
  sim::SimConfig config;
  JointVector q_ref = model::home_posture_rad();
  JointVector tau_g = JointVector::Zero();
  model::ConfigVector q0;
  sim::PostureHoldGains gains{600.0, 6.0};

  JointVector law(const double* q_joints, const double* qd_joints) const {
    JointVector tau;
    for (int j = 0; j < model::kNumJoints; ++j)
      tau[j] =
          tau_g[j] + gains.kp_Nmprad * (q_ref[j] - q_joints[j]) - gains.kd_Nmsprad * qd_joints[j];
    return tau;
  }
};

const Scene& scene() {
  static const Scene s = [] {
    Scene out;
    auto sim = std::make_unique<sim::Simulator>(model::icub_model(), out.config);
    sim->reset_standing(out.q_ref);
    out.q0 = sim->state().q;
    auto hold = std::make_unique<sim::PostureHold>(sim->model(), out.q_ref);
    hold->update(out.q0, model::VelocityVector::Zero());
    out.tau_g = hold->gravity_torques();
    return out;
  }();
  return s;
}

benchmark::internal::Benchmark* add(const char* name, void (*fn)(benchmark::State&)) {
  benchmark::internal::Benchmark* b = benchmark::RegisterBenchmark(name, fn);
  if (g_fixed_iterations > 0) b->Iterations(g_fixed_iterations);
  return b;
}

// --- Ours -----------------------------------------------------------------------------------

int contacts_in_contact(const sim::SimState& s) {
  int n = 0;
  for (const sim::ContactPoint& c : s.contacts) n += c.in_contact ? 1 : 0;
  return n;
}

void ours_period(benchmark::State& st) {
  const Scene& sc = scene();
  auto sim = std::make_unique<sim::Simulator>(model::icub_model(), sc.config);
  sim->reset_standing(sc.q_ref);
  const auto control = [&] {
    const sim::SimState& s = sim->state();
    sim->set_torque_command(sc.law(s.q.data() + 7, s.v.data() + 6));
  };
  const int settle = static_cast<int>(std::lround(kSettle_s / sc.config.period_s));
  for (int k = 0; k < settle; ++k) {
    control();
    sim->step();
  }
  if (contacts_in_contact(sim->state()) != sim::kNumContacts) {
    st.SkipWithError("not standing on 8 contacts after settling");
    return;
  }
  for (auto _ : st) {
    control();
    sim->step();
    benchmark::DoNotOptimize(sim->state().q.data());
    benchmark::ClobberMemory();
  }
  const sim::SimState& s = sim->state();
  int slipping = 0;
  for (const sim::ContactPoint& c : s.contacts) slipping += c.slipping ? 1 : 0;
  st.counters["contacts"] = contacts_in_contact(s);
  st.counters["slipping"] = slipping;
  st.counters["base_drop_mm"] = 1e3 * (sc.q0.z() - s.q.z());
  st.counters["sim_s"] = s.time_s;
  st.counters["physics_steps"] = sc.config.substeps;
  st.counters["physics_step_s"] = sc.config.period_s / sc.config.substeps;
  if (!s.q.allFinite() || contacts_in_contact(s) != sim::kNumContacts ||
      sc.q0.z() - s.q.z() > kMaxBaseDrop_m) {
    st.SkipWithError("the robot did not stay standing on 8 contacts");
  }
}

// --- MuJoCo ---------------------------------------------------------------------------------

#if ICUB_BENCH_ORACLES

constexpr double kSphereRadius_m = 0.005;
constexpr const char* kGroundBody = "bench_ground";

// The oracle URDF (tests/tools/oracle_models: free joint, no damping or limits, geometry dropped)
// with contact geometry added: a fixed 20 x 20 x 0.1 m ground box whose top face is the contact
// plane z = 0 (MuJoCo's URDF import has no plane), and under each sole a body with four spheres of
// 5 mm radius whose lowest points are our contact corners (model/foot_geometry.hpp).
std::string contact_urdf() {
  const std::string path = testing::reduced_urdf_path();
  std::string text = testing::mujoco_urdf(testing::read_text_file(path), path);
  const std::size_t end = text.rfind("</robot>");
  if (end == std::string::npos) throw std::runtime_error(path + ": no </robot>");
  std::string extra;
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "<link name=\"%s\"><collision><origin xyz=\"0 0 -0.05\"/><geometry><box "
                "size=\"20 20 0.1\"/></geometry></collision></link>\n"
                "<joint name=\"%s_fixed\" type=\"fixed\"><parent link=\"world\"/><child "
                "link=\"%s\"/></joint>\n",
                kGroundBody, kGroundBody, kGroundBody);
  extra += buf;
  for (int f = 0; f < 2; ++f) {
    const model::Foot foot = static_cast<model::Foot>(f);
    const char* sole = f == 0 ? "l_sole" : "r_sole";
    extra += std::string("<link name=\"") + sole + "_bench_contacts\">";
    for (int c = 0; c < 4; ++c) {
      const model::Vec3 p = model::foot_corner(foot, c) + model::Vec3(0.0, 0.0, kSphereRadius_m);
      std::snprintf(buf, sizeof buf,
                    "<collision><origin xyz=\"%.17g %.17g %.17g\"/><geometry><sphere "
                    "radius=\"%.17g\"/></geometry></collision>",
                    p.x(), p.y(), p.z(), kSphereRadius_m);
      extra += buf;
    }
    extra += "</link>\n";
    extra += std::string("<joint name=\"") + sole + "_bench_contacts_fixed\" type=\"fixed\">" +
             "<parent link=\"" + sole + "\"/><child link=\"" + sole +
             "_bench_contacts\"/></joint>\n";
  }
  text.insert(end, extra);
  return text;
}

struct MujocoScene {
  testing::MujocoModel m;
  testing::MujocoLayout layout;
};

const MujocoScene& mujoco_scene() {
  static const MujocoScene s = [] {
    MujocoScene out;
    out.m = testing::load_mujoco_text(contact_urdf(), "sim_bench contact scene");
    out.layout = testing::mujoco_layout(out.m.get());
    // MuJoCo's own contact model with its defaults (soft constraints, solref 0.02 1, pyramidal
    // cone, Newton solver, friction 1), at our physics step with its Euler integrator.
    out.m->opt.timestep = scene().config.period_s / scene().config.substeps;
    out.m->opt.integrator = mjINT_EULER;
    return out;
  }();
  return s;
}

void mujoco_period(benchmark::State& st) {
  const Scene& sc = scene();
  const MujocoScene& ms = mujoco_scene();
  const mjModel* m = ms.m.get();
  testing::MujocoData d(mj_makeData(m));
  testing::to_mujoco_state(ms.layout, sc.q0, model::VelocityVector::Zero(), d.get());
  mj_forward(m, d.get());
  const int substeps = sc.config.substeps;
  double q[model::kNumJoints], qd[model::kNumJoints];
  const auto control = [&] {
    for (int j = 0; j < model::kNumJoints; ++j) {
      q[j] = d->qpos[ms.layout.qpos[j]];
      qd[j] = d->qvel[ms.layout.dof[j]];
    }
    const JointVector tau = sc.law(q, qd);
    for (int j = 0; j < model::kNumJoints; ++j) d->qfrc_applied[ms.layout.dof[j]] = tau[j];
  };
  const int settle = static_cast<int>(std::lround(kSettle_s / sc.config.period_s));
  for (int k = 0; k < settle; ++k) {
    control();
    for (int i = 0; i < substeps; ++i) mj_step(m, d.get());
  }
  if (d->ncon != sim::kNumContacts) {
    st.SkipWithError(
        ("MuJoCo: " + std::to_string(d->ncon) + " contacts after settling, expected 8").c_str());
    return;
  }
  for (auto _ : st) {
    control();
    for (int i = 0; i < substeps; ++i) mj_step(m, d.get());
    benchmark::DoNotOptimize(d->qpos);
    benchmark::ClobberMemory();
  }
  const double base_z = d->qpos[ms.layout.free_qpos + 2];
  st.counters["contacts"] = d->ncon;
  st.counters["constraint_rows"] = d->nefc;
  st.counters["base_drop_mm"] = 1e3 * (sc.q0.z() - base_z);
  st.counters["sim_s"] = d->time;
  st.counters["physics_steps"] = substeps;
  st.counters["physics_step_s"] = m->opt.timestep;
  bool finite = true;
  for (int i = 0; i < m->nq; ++i) finite = finite && std::isfinite(d->qpos[i]);
  if (!finite || d->ncon != sim::kNumContacts || sc.q0.z() - base_z > kMaxBaseDrop_m) {
    st.SkipWithError("MuJoCo: the robot did not stay standing on 8 contacts");
  }
}

#endif  // ICUB_BENCH_ORACLES

// --icub_iterations=N (tests/bench/bench_flags.hpp).
bool parse_own_flags(int& argc, char** argv) {
  return strip_iterations_flag(argc, argv, g_fixed_iterations);
}

}  // namespace
}  // namespace icub::bench

int main(int argc, char** argv) {
  namespace bench = icub::bench;
  if (!bench::parse_own_flags(argc, argv)) {
    std::fputs("sim_bench: --icub_iterations wants a positive integer\n", stderr);
    return 1;
  }
  benchmark::SetDefaultTimeUnit(benchmark::kMicrosecond);
  (void)bench::scene();  // model and standing scene built before any timing
  bench::add("sim/ours_period", bench::ours_period);
#if ICUB_BENCH_ORACLES
  (void)bench::mujoco_scene();
  bench::add("sim/mujoco_period", bench::mujoco_period);
  benchmark::AddCustomContext("icub_oracles", "ON");
#else
  benchmark::AddCustomContext("icub_oracles", "OFF");
#endif
  bench::add_build_context();
  const icub::sim::SimConfig config = bench::scene().config;
  benchmark::AddCustomContext("icub_period_s", std::to_string(config.period_s));
  benchmark::AddCustomContext("icub_substeps", std::to_string(config.substeps));
  return bench::run_benchmarks(argc, argv);
}
