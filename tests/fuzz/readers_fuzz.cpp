// libFuzzer targets for the configuration readers, one program with one name per reader
// (readers_fuzz_test.sh links <reader>_fuzz to it; the name it runs under picks the reader):
//   experiment  hil::parse_push_experiment    scenario  sim::parse_scenario
//   topology    firmware_if::parse_topology   fault     hil::parse_fault_scenario, against the
//   config      hil::parse_robot_config                 topology file ICUB_FUZZ_TOPOLOGY
// The fuzzer's bytes are the file's text, read through the reader's from-text entry point with
// the source name kSource. Accepted outcomes: a result that keeps the invariants its header
// documents (checked below), or a std::runtime_error whose message starts with "<source>:"
// (file, then line or field). Anything else aborts, so that libFuzzer saves the input: a message
// without its source, a yaml-cpp exception that got through, another exception type, a broken
// invariant. Crashes, sanitizer reports and hangs (-timeout) are libFuzzer's own.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <set>
#include <stdexcept>
#include <string>
#include <string_view>
#include <typeinfo>

#include <yaml-cpp/exceptions.h>

#include "firmware_if/topology.hpp"
#include "hil/experiments/push_experiment.hpp"
#include "hil/runtime/robot_config.hpp"
#include "hil/sil/fault_scenario.hpp"
#include "model/generated/icub_model_data.hpp"
#include "model/model.hpp"
#include "sim/scenario.hpp"
#include "sim/simulator.hpp"

#ifndef ICUB_FUZZ_TOPOLOGY
#error "ICUB_FUZZ_TOPOLOGY: the path of the topology file the fault scenarios are read against"
#endif

namespace icub::fuzz {
namespace {

using namespace icub::firmware_if;
using namespace icub::hil;

constexpr const char* kSource = "fuzz.yaml";

[[noreturn]] void fail(const char* what, const std::string& detail) {
  std::fprintf(stderr, "reader fuzz: %s: %s\n", what, detail.c_str());
  std::abort();
}

void require(bool ok, const char* what) {
  if (!ok) fail("broken invariant", what);
}
bool finite(double x) { return std::isfinite(x); }
template <class V>
bool all_finite(const V& v) {
  for (decltype(v.size()) i = 0; i < v.size(); ++i) {
    if (!std::isfinite(static_cast<double>(v[i]))) return false;
  }
  return true;
}

// "<source>:..." (the readers' message format: file, then line or field).
bool names_source(const std::string& message, const std::string& source) {
  return message.size() > source.size() && message.compare(0, source.size(), source) == 0 &&
         message[source.size()] == ':';
}

// Runs read_and_check(text) and judges how it ended (see the file comment).
template <class F>
int run_reader(const std::uint8_t* data, std::size_t size, F&& read_and_check) {
  // ICUB_FUZZ_PRINT set: each input's outcome on stderr (running the program on files).
  static const bool print = std::getenv("ICUB_FUZZ_PRINT") != nullptr;
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    read_and_check(text);
    if (print) std::fprintf(stderr, "accepted\n");
  } catch (const YAML::Exception& e) {  // a std::runtime_error too, but the reader's to translate
    fail("a yaml-cpp exception got out of the reader", e.what());
  } catch (const std::runtime_error& e) {
    if (print) std::fprintf(stderr, "refused: %s\n", e.what());
    if (!names_source(e.what(), kSource))
      fail("an error that does not start with the source", e.what());
  } catch (const std::exception& e) {
    fail("an exception other than std::runtime_error",
         std::string(typeid(e).name()) + ": " + e.what());
  } catch (...) {
    fail("an exception other than std::runtime_error", "not a std::exception");
  }
  return 0;
}

// ---- scenario (sim/scenario.hpp's format comment); the experiment's scenario too

bool finite_channel(const sim::ChannelNoise& c) {
  return finite(c.noise_std) && finite(c.bias) && finite(c.quantum);
}

void check_scenario(const sim::Scenario& s) {
  require(s.source == kSource, "the scenario's source is the name passed in");
  require(finite(s.duration_s) && s.duration_s > 0.0, "duration_s finite and > 0");
  require(finite(s.sim.period_s) && s.sim.period_s > 0.0, "sim.period_s finite and > 0");
  require(s.sim.substeps >= 1, "sim.substeps >= 1");
  const sim::ContactParams& c = s.sim.contact;
  require(finite(c.normal_stiffness_Npm) && finite(c.normal_damping_Nspm) &&
              finite(c.tangential_stiffness_Npm) && finite(c.tangential_damping_Nspm) &&
              finite(c.friction_coefficient),
          "sim.contact finite");
  const sim::JointParams& j = s.sim.joints;
  require(finite(j.damping_Nmsprad) && finite(j.coulomb_Nm) && finite(j.coulomb_width_radps) &&
              finite(j.stop_stiffness_Nmprad) && finite(j.stop_damping_Nmsprad) &&
              finite(j.actuator_time_constant_s),
          "sim.joints finite");
  require(all_finite(s.initial.q_joints_rad), "initial.joints_deg finite");
  require(finite(s.initial.drop_height_m) && s.initial.drop_height_m >= 0.0,
          "initial.drop_height_m finite and >= 0");
  require(all_finite(s.initial.base_position_m) && all_finite(s.initial.base_rpy_rad),
          "initial base pose finite");
  require(finite(s.hold.gains.kp_Nmprad) && finite(s.hold.gains.kd_Nmsprad),
          "posture_hold gains finite");
  const int gc = static_cast<int>(s.hold.gravity_compensation);
  require(gc >= 0 && gc <= static_cast<int>(sim::GravityCompensation::kOff),
          "gravity_compensation one of live, frozen, off");
  require(s.pushes.size() <= static_cast<std::size_t>(sim::kMaxPushes), "at most kMaxPushes");
  for (const sim::ScenarioPush& p : s.pushes) {
    require(p.push.body >= 0 && p.push.body < model::kNumBodies, "a push's body is a body");
    require(all_finite(p.push.p_BPoint), "a push's point finite");
    require(all_finite(p.push.direction_W) && std::abs(p.push.direction_W.norm() - 1.0) < 1e-9,
            "a push's direction a unit vector");
    require(finite(p.push.force_N) && p.push.force_N >= 0.0, "a push's force finite and >= 0");
    require(finite(p.push.start_s) && p.push.start_s >= 0.0, "a push's start finite and >= 0");
    require(finite(p.push.duration_s) && p.push.duration_s > 0.0,
            "a push's duration finite and > 0");
  }
  const sim::SensorConfig& n = s.sensors;
  require(finite_channel(n.encoder_rad) && finite_channel(n.joint_velocity_radps) &&
              finite_channel(n.joint_torque_Nm) && finite_channel(n.ft_force_N) &&
              finite_channel(n.ft_torque_Nm) && finite_channel(n.imu_orientation_rad) &&
              finite_channel(n.imu_gyro_radps) && finite_channel(n.imu_accel_mps2) &&
              finite(n.imu_heading_rad),
          "sensors finite");
  for (int b = 0; b < model::kNumBodies; ++b) {
    const auto k = static_cast<std::size_t>(b);
    require(finite(s.mismatch.mass_scale[k]) && s.mismatch.mass_scale[k] > 0.0 &&
                finite(s.mismatch.inertia_scale[k]) && s.mismatch.inertia_scale[k] > 0.0,
            "mismatch scales finite and > 0");
  }
  require(finite(s.fall.min_base_height_m), "fall.min_base_height_m finite");
  require(finite(s.fall.max_tilt_deg) && s.fall.max_tilt_deg > 0.0 && s.fall.max_tilt_deg <= 180.0,
          "fall.max_tilt_deg in (0, 180]");
  require(finite(s.fall.touch_margin_m) && s.fall.touch_margin_m >= 0.0,
          "fall.touch_margin_m finite and >= 0");
}

// ---- experiment (hil/experiments/push_experiment.hpp's format comment)

// The body of the link's name, -1 for a frame of interest, -2 for neither.
int named_body(const std::string& link) {
  for (int b = 0; b < model::kNumBodies; ++b) {
    if (link == model::generated::kBodies[b].name) return b;
  }
  for (const std::string_view f : model::kFrameNames) {
    if (link == f) return -1;
  }
  return -2;
}

void check_experiment(const PushExperiment& e) {
  check_scenario(e.scenario);
  require(e.source == kSource, "the experiment's source is the name passed in");
  require(e.rate_hz == 1000 || e.rate_hz == 100, "rate_hz 1000 or 100");
  require(finite(e.one_foot_at_s) && e.one_foot_at_s >= 0.0, "one_foot_at_s finite and >= 0");
  require(!e.pushes.empty() && e.pushes.size() <= static_cast<std::size_t>(kMaxExperimentPushes),
          "1 to kMaxExperimentPushes pushes");
  require(e.push_list || e.pushes.size() == 1, "push: one push");
  for (const ExperimentPush& p : e.pushes) {
    require(finite(p.delay_s) && p.delay_s >= 0.0 && p.delay_s <= 3600.0,
            "a push's delay finite and in [0, 3600]");
    require(e.push_list || p.timing == PushTiming::kAfterOneFoot, "push: after one-foot balance");
    require(p.event >= 1 && p.event <= 100, "a push's event in [1, 100]");
    require(finite(p.j0_fraction) && p.j0_fraction >= 0.0 && finite(p.impulse_Ns) &&
                p.impulse_Ns >= 0.0,
            "push.j0_fraction and impulse_Ns finite and >= 0");
    require(p.j0_fraction == 0.0 || p.impulse_Ns == 0.0,
            "push: j0_fraction or impulse_Ns, not both");
    require(finite(p.duration_s) && p.duration_s > 0.0, "push.duration_s finite and > 0");
    require(finite(p.impulse_Ns / p.duration_s),
            "the push's force (impulse_Ns over duration_s) finite");
    const double len = std::hypot(p.direction_xy[0], p.direction_xy[1]);
    require(all_finite(p.direction_xy) && std::abs(len - 1.0) < 1e-9,
            "push.direction a unit vector");
    const int body = named_body(p.link);
    require(body != -2, "push.link a body or a frame name");
    require(p.body >= -1 && p.body < model::kNumBodies, "push body -1 or a body");
    if (p.body == -1) require(p.link == "chest", "push body -1 (default) with link chest");
    if (p.body != -1 && body >= 0) require(p.body == body, "push body the link's");
    require(all_finite(p.point_m) && all_finite(p.point_B_m), "push.point_m finite");
  }
  require(finite(e.step_time_s) && e.step_time_s >= 0.2 && e.step_time_s <= 2.0,
          "step_time_s in [0.2, 2]");
  require(finite(e.trigger_angular_momentum_gain) && e.trigger_angular_momentum_gain >= 0.0,
          "trigger_angular_momentum_gain finite and >= 0");
  require(finite(e.gain_ramp_s) && e.gain_ramp_s >= 0.0, "gain_ramp_s finite and >= 0");
  require(finite(e.settle_s) && e.settle_s >= kMinSettle_s, "settle_s finite and >= 3");
  require(finite(e.max_duration_s) && e.max_duration_s > 0.0, "max_duration_s finite and > 0");
}

// ---- topology (firmware_if/topology.hpp): every joint and sensor on one board, the slots
// pointing back at it, streams in (0, control rate], addresses 1-14 (joint boards 1-4)

bool positive(double x) { return finite(x) && x > 0.0; }
// A board's stream: no faster than the host reads it.
bool rate(const Topology& t, double hz) { return positive(hz) && hz <= t.control_rate_hz; }

// The board a slot names.
const BoardConfig& slot_board(const Topology& t, int bus, int board, std::uint8_t address) {
  require(bus >= 0 && bus < static_cast<int>(t.buses.size()), "a slot's bus in range");
  const BusConfig& b = t.buses[static_cast<std::size_t>(bus)];
  require(board >= 0 && board < static_cast<int>(b.boards.size()), "a slot's board in range");
  const BoardConfig& c = b.boards[static_cast<std::size_t>(board)];
  require(c.address == address, "a slot's address its board's");
  return c;
}

void check_topology(const Topology& t) {
  require(t.source == kSource, "the topology's source is the name passed in");
  require(positive(t.control_rate_hz), "control_rate_hz finite and > 0");
  require(t.silent_after_periods >= 1 && t.stale_after_periods >= 1, "detection periods >= 1");
  require(!t.buses.empty(), "at least one bus");
  std::set<std::string> names, interfaces;
  for (const BusConfig& b : t.buses) {
    require(names.insert(b.name).second, "bus names unique");
    require(interfaces.insert(b.interface).second, "bus interfaces unique");
    require(!b.interface.empty(), "an interface name");
    require(positive(b.bitrate_bps) && b.bitrate_bps <= 1e6, "bitrate_bps in (0, 1e6]");
    require(positive(b.load_limit) && b.load_limit <= 1.0, "load_limit in (0, 1]");
    require(finite(b.polling_hz) && b.polling_hz >= 0.0, "polling_hz finite and >= 0");
    std::set<int> addresses;
    for (const BoardConfig& c : b.boards) {
      require(c.address >= 1 && c.address <= 14, "board address 1-14");
      require(addresses.insert(c.address).second, "board addresses unique on a bus");
      switch (c.kind) {
        case BoardKind::kJoint:
          require(c.joint.joint >= 0 && c.joint.joint < model::kNumJoints, "a joint board's joint");
          require(c.address <= 4, "a joint board's address 1-4 (the setpoint frame's words)");
          require(rate(t, c.joint.feedback_hz) && rate(t, c.joint.status_hz),
                  "joint board rates in (0, control_rate_hz]");
          require(finite(c.joint.status_sporadic_max_hz) && c.joint.status_sporadic_max_hz >= 0.0,
                  "status_sporadic_max_hz finite and >= 0");
          require(positive(c.joint.watchdog_s), "watchdog_s finite and > 0");
          break;
        case BoardKind::kStrain:
          require(c.strain.sensor == Sensor::kLeftFootFt || c.strain.sensor == Sensor::kRightFootFt,
                  "a strain board's sensor a foot F/T");
          require(rate(t, c.strain.rate_hz), "strain board rate in (0, control_rate_hz]");
          require(positive(c.strain.force_full_scale_N) && positive(c.strain.torque_full_scale_Nm),
                  "strain board full scales finite and > 0");
          break;
        case BoardKind::kInertial:
          require(rate(t, c.inertial.quaternion_hz) && rate(t, c.inertial.gyro_hz) &&
                      rate(t, c.inertial.accelerometer_hz),
                  "inertial board rates in (0, control_rate_hz]");
          break;
        default:
          fail("broken invariant", "a board kind out of its enum");
      }
    }
  }
  for (int j = 0; j < model::kNumJoints; ++j) {
    const JointSlot& s = t.joints[static_cast<std::size_t>(j)];
    const BoardConfig& c = slot_board(t, s.bus, s.board, s.address);
    require(c.kind == BoardKind::kJoint && c.joint.joint == j, "a joint's slot names its board");
  }
  for (int k = 0; k < kNumSensors; ++k) {
    const SensorSlot& s = t.sensors[static_cast<std::size_t>(k)];
    const BoardConfig& c = slot_board(t, s.bus, s.board, s.address);
    const bool ok = k == static_cast<int>(Sensor::kImu)
                        ? c.kind == BoardKind::kInertial
                        : c.kind == BoardKind::kStrain && static_cast<int>(c.strain.sensor) == k;
    require(ok, "a sensor's slot names its board");
  }
}

// ---- fault (hil/sil/fault_scenario.hpp): names resolved against the topology, at most one
// frame fault, probabilities in (0, 1], counts >= 1, times finite

const firmware_if::Topology& topology() {
  static const firmware_if::Topology t = firmware_if::load_topology(ICUB_FUZZ_TOPOLOGY);
  return t;
}

void check_fault(FaultKind kind, const FaultTarget& w, const FaultWhen& when,
                 const FaultParameters& p, double detection_bound_s) {
  const firmware_if::Topology& t = topology();
  require(static_cast<int>(kind) < kNumFaultKinds, "the kind in its enum");
  require(w.bus_index >= -1 && w.bus_index < static_cast<int>(t.buses.size()),
          "where.bus -1 (all) or a bus of the topology");
  if (w.bus_index >= 0) {
    require(t.buses[static_cast<std::size_t>(w.bus_index)].name == w.bus, "where.bus its index's");
  }
  require(w.joint_index >= -1 && w.joint_index < model::kNumJoints, "where.joint -1 or a joint");
  if (w.joint_index >= 0)
    require(w.joint == model::kJointNames[w.joint_index], "where.joint its index's");
  require(static_cast<int>(w.sensor_id) < firmware_if::kNumSensors, "where.sensor in its enum");
  require(static_cast<int>(w.direction) <= static_cast<int>(FrameDirection::kBoth),
          "where.direction in its enum");
  require((w.id_match & ~w.id_mask) == 0 && w.id_mask <= 0x7FF, "where.id_match within id_mask");
  require(static_cast<int>(when.from) <= static_cast<int>(FaultClock::kTouchdown),
          "when.from in its enum");
  require(finite(when.start_s), "when.start_s finite");
  if (when.from == FaultClock::kRun) require(when.start_s >= 0.0, "when.start_s >= 0 from the run");
  require(finite(when.duration_s) && (when.duration_s == -1.0 || when.duration_s > 0.0),
          "when.duration_s -1 (to the end) or finite and > 0");
  require(when.duration_cycles == -1 || when.duration_cycles >= 1, "when.duration_cycles");
  if (when.duration_cycles >= 1) require(when.duration_s > 0.0, "duration_cycles sets duration_s");
  require(finite(p.probability) && p.probability >= 0.0 && p.probability <= 1.0,
          "parameters.probability in [0, 1]");
  require(p.burst_cycles >= 0 && p.burst_period_cycles >= 0 && p.delay_cycles >= 0,
          "cycle counts >= 0");
  if (p.burst_cycles > 0) require(p.burst_period_cycles > p.burst_cycles, "a burst's period");
  require(finite(p.offset_rad) && finite(p.beyond_limit_rad) && p.beyond_limit_rad >= 0.0,
          "encoder parameters finite");
  require(all_finite(p.force_N) && all_finite(p.torque_Nm), "ft_spike finite");
  require(p.frames >= 1 && p.frames_per_cycle >= 1 && p.overrun_cycles >= 1, "counts >= 1");
  require(detection_bound_s == -1.0 || (finite(detection_bound_s) && detection_bound_s > 0.0),
          "detection_bound_s -1 or finite and > 0");
}

void check_fault_scenario(const FaultScenario& s) {
  require(s.source == kSource, "the scenario's source is the name passed in");
  require(!s.name.empty(), "a name");
  check_fault(s.kind, s.where, s.when, s.parameters, s.expect.detection_bound_s);
  int frame_faults = is_frame_fault_kind(s.kind) ? 1 : 0;
  for (const FaultSpec& f : s.also) {
    check_fault(f.kind, f.where, f.when, f.parameters, f.detection_bound_s);
    frame_faults += is_frame_fault_kind(f.kind) ? 1 : 0;
  }
  require(frame_faults <= 1, "at most one frame fault");
  require(static_cast<int>(s.expect.reaction) <= static_cast<int>(FaultReaction::kSafeStop),
          "expect.reaction in its enum");
  require(static_cast<int>(s.expect.outcome) <= static_cast<int>(FaultOutcome::kNotCapturable),
          "expect.outcome in its enum");
  require(finite(s.expect.judge_after_s) && s.expect.judge_after_s > 0.0,
          "expect.judge_after_s finite and > 0");
  require(fault_count(s) == 1 + s.also.size(), "fault_count");
  for (std::size_t k = 0; k < fault_count(s); ++k) {
    const FaultScenario one = single_fault(s, k);
    require(one.also.empty() && one.kind == (k == 0 ? s.kind : s.also[k - 1].kind), "single_fault");
  }
}

// ---- config (hil/runtime/robot_config.hpp): written by print-config's writer
// (write_robot_config) and read again, an accepted configuration writes the same text

// A second source name, so that a refusal of the written text cannot pass for the input's.
constexpr const char* kWritten = "written.yaml";

void check_config(const RobotConfig& c) {
  const std::string written = write_robot_config(c);
  RobotConfig again;
  try {
    again = parse_robot_config(written, kWritten);
  } catch (const std::exception& e) {
    fail("the written configuration does not read back", e.what() + ("\n" + written));
  }
  const std::string rewritten = write_robot_config(again);
  if (rewritten != written) {
    fail("the configuration read back writes another text",
         "first:\n" + written + "\nthen:\n" + rewritten);
  }
}

// ---- the targets

struct Target {
  const char* name;
  void (*read_and_check)(const std::string& text);
};
constexpr Target kTargets[] = {
    {"experiment",
     [](const std::string& t) { check_experiment(parse_push_experiment(t, kSource)); }},
    {"scenario", [](const std::string& t) { check_scenario(sim::parse_scenario(t, kSource)); }},
    {"topology", [](const std::string& t) { check_topology(parse_topology(t, kSource)); }},
    {"fault",
     [](const std::string& t) {
       check_fault_scenario(parse_fault_scenario(t, kSource, topology()));
     }},
    {"config", [](const std::string& t) { check_config(parse_robot_config(t, kSource)); }},
};
const Target* g_target = nullptr;

}  // namespace
}  // namespace icub::fuzz

// The program's name, "<target>_fuzz", picks the target.
extern "C" int LLVMFuzzerInitialize(int* argc, char*** argv) {
  using namespace icub::fuzz;
  std::string name = *argc > 0 ? (*argv)[0] : "";
  name = name.substr(name.find_last_of('/') + 1);
  for (const Target& t : kTargets) {
    if (name == std::string(t.name) + "_fuzz") g_target = &t;
  }
  if (g_target == nullptr) fail("unknown target", name + " (run it as <target>_fuzz)");
  topology();  // read once, outside the timed inputs; a bad file aborts here
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return icub::fuzz::run_reader(data, size, icub::fuzz::g_target->read_and_check);
}
