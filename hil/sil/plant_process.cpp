// The plant process of SIL modes 2-4 (hil/sil/sil_modes.hpp).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <ostream>
#include <stdexcept>
#include <string>
#include <vector>

#include "firmware_if/shared_bus.hpp"
#include "firmware_if/socketcan.hpp"
#include "firmware_if/virtual_bus.hpp"
#include "hil/experiments/push_runner.hpp"
#include "hil/runtime/csv_columns.hpp"
#include "hil/runtime/periodic_schedule.hpp"
#include "hil/runtime/realtime.hpp"
#include "hil/runtime/stop_signal.hpp"
#include "hil/runtime/telemetry_logger.hpp"
#include "hil/sil/plant_node.hpp"
#include "hil/sil/process_link.hpp"
#include "hil/sil/sil_modes.hpp"
#include "hil/sil/sil_setup.hpp"
#include "hil/sil/sim_truth.hpp"
#include "sim/fall_detector.hpp"
#include "sim/model_mismatch.hpp"

namespace icub::hil {
namespace {

using control::Phase;

constexpr double kAfterFall_s = 0.5;
constexpr double kTouchdownWeightFraction = 0.1;
constexpr int kLockstepTimeoutMs = 30000;

// The experiment on the plant's side: the push, and the judgement from the simulator's truth
// and the controller's published status (hil/sil/sil_modes.hpp): recovered() of
// hil/experiments/recovery.hpp, as in one process. noexcept, no heap after construction.
class PlantJudge {
 public:
  PlantJudge(const PushExperiment& e, PlantNode& plant)
      : e_(e),
        plant_(&plant),
        config_(experiment_controller_config(e)),
        standing_(standing_config(e)) {
    period_s_ = e.scenario.sim.period_s;
    update_truth(plant.sim(), truth_);
    omega0_start_ = truth_.omega0;
    const model::Model& m = plant.model();
    weight_N_ = m.total_mass_kg * m.gravity_W.norm();
  }

  // Before the period starting now: what the controller reported after its last cycle.
  void before_period(const ControllerStatus& s) noexcept {
    const double t = plant_->time_s();
    const auto phase = static_cast<Phase>(s.phase);
    phase_ = phase;
    if (!r_.judged) {  // after the verdict the controller stops: not the run's outcome
      r_.final_phase = phase;
      r_.faults = s.faults;
    }
    if (phase == Phase::kOneFootBalance && r_.one_foot_reached_s < 0.0) r_.one_foot_reached_s = t;
    if (phase == Phase::kSafeStop && r_.safe_stop_s < 0.0 && r_.judged_at_s < 0.0) {
      r_.safe_stop_s = t;
    }
    if (phase == Phase::kStep) {
      const Eigen::Vector2d target(s.step_target_xy[0], s.step_target_xy[1]);
      const Eigen::Vector2d cp(s.capture_point_xy[0], s.capture_point_xy[1]);
      if (!r_.triggered) {
        r_.triggered = true;
        r_.trigger_s = t;
        r_.swing_start_W =
            model::frame_pose(truth_.data, model::sole_frame(model::other(e_.stance))).p.head<2>();
        r_.predicted_cp_at_trigger_W = cp;
      }
      r_.predicted_cp_last_W = cp;
      r_.final_target_W = target;
      r_.target_clamped = s.step_clamped != 0;
    }
    const bool ready = r_.one_foot_reached_s >= 0.0 && !r_.fall.fallen && r_.safe_stop_s < 0.0;
    const ExperimentPush& p = e_.pushes[0];
    if (ready && !r_.push_applied && push_start_s_ < 0.0 &&
        t + 0.5 * period_s_ >= r_.one_foot_reached_s + p.delay_s) {
      push_start_s_ = t;
      const double n = std::hypot(p.direction_xy[0], p.direction_xy[1]);
      const std::array<double, 2> d = {p.direction_xy[0] / n, p.direction_xy[1] / n};
      const PushBounds b =
          push_bounds(config_, bounds_support(truth_, false, e_.stance, Eigen::Vector2d::Zero()),
                      plant_->model().total_mass_kg, omega0_start_, d);
      r_.r_max_m = b.r_max_m;
      r_.j0_Ns = b.j0_Ns;
      r_.j1_Ns = b.j1_Ns;
      r_.j2_Ns = b.j2_Ns;
      r_.omega0 = omega0_start_;
      r_.impulse_Ns = p.j0_fraction > 0.0 ? p.j0_fraction * r_.j0_Ns : p.impulse_Ns;
      if (r_.impulse_Ns > 0.0) {
        sim::Push push;
        push.body = p.body;
        push.p_BPoint = p.point_B_m;
        push.direction_W = model::Vec3(d[0], d[1], 0.0);
        push.duration_s = p.duration_s;
        push.force_N = r_.impulse_Ns / p.duration_s;
        push.start_s = t;
        r_.push_applied = plant_->sim().add_push(push);
        r_.push_start_s = t;
        if (r_.push_applied) {
          r_.push_end_s = t + push.duration_s;
          r_.pushes_applied = 1;
          r_.pushes_end_s = r_.push_end_s;
        }
      }
    }
  }

  // After the period (the simulator stepped): truth, fall, touchdown, rest.
  void after_period() noexcept {
    const sim::Simulator& sim = plant_->sim();
    const double t = sim.state().time_s;
    update_truth(sim, truth_);
    r_.simulated_s = t;
    fz_[0] = fz_[1] = 0.0;
    for (int k = 0; k < sim::kNumContacts; ++k) fz_[k / 4] += sim.state().contacts[k].force_W.z();
    if (r_.push_applied && !r_.touched_down && r_.triggered &&
        fz_[static_cast<int>(model::other(e_.stance))] > kTouchdownWeightFraction * weight_N_) {
      record_touchdown(truth_, e_.stance, t, r_);
    }
    const bool step_under_way = phase_ == Phase::kStep || (r_.triggered && !r_.touched_down);
    judge_tick(sim, truth_, e_, t, period_s_, step_under_way, standing_, r_);
  }

  // The run is over: judged, diverged, fallen (plus 0.5 s), safe stop (plus 0.5 s) or out of
  // time.
  bool over() const noexcept {
    const double t = r_.simulated_s;
    return r_.judged || r_.diverged_s >= 0.0 ||
           (r_.fall.fallen && t >= r_.fall_time_s + kAfterFall_s) ||
           (r_.safe_stop_s >= 0.0 && t >= r_.safe_stop_s + kAfterFall_s) ||
           t + 0.5 * period_s_ >= e_.max_duration_s;
  }

  const PushResult& result() const noexcept { return r_; }
  const Truth& truth() const noexcept { return truth_; }
  double foot_fz(int foot) const noexcept { return fz_[foot]; }

 private:
  PushExperiment e_;
  PlantNode* plant_;
  control::ControllerConfig config_;
  double period_s_ = 0.001;
  Truth truth_;
  double omega0_start_ = 0.0;
  double weight_N_ = 0.0;
  double push_start_s_ = -1.0;
  double fz_[2] = {0.0, 0.0};
  Phase phase_ = Phase::kStartup;  // the controller's, as last reported
  sim::StandingMonitor standing_;
  PushResult r_;
};

// The truth CSV's row.
struct PlantRecord {
  double time_s = 0.0;
  std::uint8_t phase = 0;  // the controller's, as last reported
  std::uint8_t on_crane = 0;
  std::uint8_t new_setpoints = 0;  // joint boards that took a setpoint this period
  double com[3] = {0, 0, 0};
  double icp[2] = {0, 0};
  double r_sole[3] = {0, 0, 0};
  double fz[2] = {0, 0};
  double push[2] = {0, 0};
  std::int64_t lateness_ns = 0;
};

void csv_phase_name(std::ostream& o, std::uint8_t phase) {
  o << control::phase_name(static_cast<Phase>(phase));
}
void csv_count(std::ostream& o, std::uint8_t n) { o << static_cast<unsigned>(n); }

// The truth CSV's columns (hil/runtime/csv_columns.hpp): header and rows from this one list.
template <class V>
void visit_columns(V& v, const PlantRecord& r) {
  v.column("time_s", r.time_s, CsvFixed{6});
  v.column("controller_phase", r.phase, csv_phase_name);
  v.column("on_crane", r.on_crane, csv_count);
  v.column("boards_with_new_setpoint", r.new_setpoints, csv_count);
  v.axes("com_", "xyz", "_m", r.com, CsvFixed{6});
  v.axes("icp_", "xy", "_m", r.icp, CsvFixed{6});
  v.axes("r_sole_", "xyz", "_m", r.r_sole, CsvFixed{6});
  v.column("l_fz_N", r.fz[0], CsvFixed{3});
  v.column("r_fz_N", r.fz[1], CsvFixed{3});
  v.column("push_fx_N", r.push[0], CsvFixed{3});
  v.column("push_fy_N", r.push[1], CsvFixed{3});
  v.column("lateness_us", r.lateness_ns, csv_ns_as_us);
}

void format_plant(std::ostream& o, const PlantRecord& r) {
  CsvStreamWriter row(o);
  visit_columns(row, r);
}

// The board side's transports: a shared virtual bus per bus (paced), or a socket per board.
struct PlantBuses {
  std::vector<std::unique_ptr<firmware_if::SharedBusHost>> shared;
  std::vector<std::unique_ptr<firmware_if::VirtualBusPort>> virtual_ports;
  std::vector<std::unique_ptr<firmware_if::SocketCan>> sockets;
  std::vector<std::unique_ptr<CountingTransport>> counted;  // per board (vcan modes)
  std::vector<int> board_bus;                               // per board
  std::vector<firmware_if::CanTransport*> ports;            // per board

  PlantBuses(const SilOptions& o, const firmware_if::Topology& t) {
    for (std::size_t b = 0; b < t.buses.size(); ++b) {
      const firmware_if::BusConfig& bus = t.buses[b];
      if (o.mode == SilMode::kPaced) {
        firmware_if::VirtualBusConfig bc;
        bc.bitrate_bps = bus.bitrate_bps;
        shared.push_back(std::make_unique<firmware_if::SharedBusHost>(
            sil_detail::bus_segment(o, bus), bc, std::vector<std::string>{"host"}));
      }
      for (const firmware_if::BoardConfig& c : bus.boards) {
        board_bus.push_back(static_cast<int>(b));
        if (o.mode == SilMode::kPaced) {
          virtual_ports.push_back(
              std::make_unique<firmware_if::VirtualBusPort>(shared.back()->bus(), c.name));
          ports.push_back(virtual_ports.back().get());
        } else {
          firmware_if::SocketCanConfig sc;
          sc.interface = bus.interface;
          sc.accept_ids = sil_detail::host_ids();
          sockets.push_back(std::make_unique<firmware_if::SocketCan>(sc));
          counted.push_back(
              std::make_unique<CountingTransport>(*sockets.back(), sockets.back()->fd()));
          ports.push_back(counted.back().get());
        }
      }
    }
  }
  void pump(std::int64_t bus_ns) noexcept {
    for (auto& s : shared) s->pump(bus_ns);
  }
  // A shared bus whose segment held what no side of it writes (firmware_if/shared_bus.hpp).
  bool corrupt() const noexcept {
    for (const auto& s : shared) {
      if (s->corrupt()) return true;
    }
    return false;
  }
  std::string corruption() const {
    std::string c;
    for (const auto& s : shared) {
      if (s->corrupt()) c += (c.empty() ? "" : "; ") + s->corruption();
    }
    return c;
  }
  // Frames the boards of each bus have sent so far (vcan modes).
  void sent_per_bus(std::array<std::uint64_t, kSilMaxBuses>& n) const noexcept {
    n.fill(0);
    for (std::size_t k = 0; k < counted.size(); ++k) {
      n[static_cast<std::size_t>(board_bus[k])] += counted[k]->sent();
    }
  }
};

void log_record(TelemetryLogger<PlantRecord>& log, const PlantNode& plant, const PlantJudge& j,
                std::int64_t lateness_ns) noexcept {
  PlantRecord r;
  r.time_s = plant.time_s();
  r.phase = static_cast<std::uint8_t>(j.result().final_phase);
  r.on_crane = plant.on_crane() ? 1 : 0;
  r.new_setpoints = static_cast<std::uint8_t>(plant.boards_with_new_setpoint());
  const Truth& t = j.truth();
  for (int k = 0; k < 3; ++k) r.com[k] = t.data.p_WCom[k];
  r.icp[0] = t.icp.x();
  r.icp[1] = t.icp.y();
  const model::Se3& X_WR = model::frame_pose(t.data, model::Frame::kRightSole);
  for (int k = 0; k < 3; ++k) r.r_sole[k] = X_WR.p[k];
  r.fz[0] = j.foot_fz(0);
  r.fz[1] = j.foot_fz(1);
  r.push[0] = plant.sim().state().push_force_W.x();
  r.push[1] = plant.sim().state().push_force_W.y();
  r.lateness_ns = lateness_ns;
  (void)log.log_state(r);  // false: no CSV, or the ring full (TelemetryStats counts it)
}

// Segments of this session that a dead run had left behind, replaced (ShmSegment::create).
void report_reclaimed(const SupervisorSegment& status, const PlantBuses& buses, const SilOptions& o,
                      std::ostream& out) {
  int n = status.reclaimed_from() != 0 ? 1 : 0, pid = status.reclaimed_from();
  for (const auto& s : buses.shared) {
    if (s->reclaimed_from() == 0) continue;
    ++n;
    pid = s->reclaimed_from();
  }
  if (n > 0) {
    out << "[sil-plant] reclaimed " << n << " shared memory segment(s) of session " << o.session
        << " left behind by an ended run (pid " << pid << ")\n"
        << std::flush;
  }
}

// Wall time of a bus time offset in the period (the clock stretched by the time scale).
std::int64_t wall_ns(const SilOptions& o, std::int64_t bus_ns) {
  return static_cast<std::int64_t>(std::llround(static_cast<double>(bus_ns) * o.time_scale));
}

// The time scale and the host's read within the period; throws std::runtime_error naming the
// option.
void check_timing(const SilOptions& o, std::int64_t T, std::int64_t read_at) {
  if (!(o.time_scale >= 1.0 && o.time_scale <= 1000.0)) {
    throw std::runtime_error("--time-scale " + std::to_string(o.time_scale) +
                             ": expected 1 to 1000");
  }
  if (o.time_scale != 1.0 && o.mode == SilMode::kLockstep) {
    throw std::runtime_error("--time-scale: lockstep has no wall clock to stretch");
  }
  if (read_at <= 200'000 || read_at >= T - 200'000) {
    throw std::runtime_error("--read-at " + std::to_string(o.read_at_ms) + ": expected 0.2 to " +
                             std::to_string(1e-6 * static_cast<double>(T - 200000)) +
                             " ms into the period");
  }
}

// The period loop of sil_plant_command: what it set up, and the counts the report gives.
struct PlantRun {
  const SilOptions& o;
  const PushExperiment& e;
  const firmware_if::Topology& topology;
  std::int64_t T;
  std::int64_t read_at;
  SupervisorSegment& status;
  PlantBuses& buses;
  const std::unique_ptr<PlantNode>& plant;
  const std::unique_ptr<PlantJudge>& judge;
  TelemetryLogger<PlantRecord>& log;
  LockstepChannel& channel;
  PeriodicSchedule& schedule;
  bool lockstep;
  double t0;
  std::int64_t start_ns;

  std::int64_t k = 0, release = 0, lateness = 0, worst_read_pump_late = 0;
  std::int64_t late_read_pumps = 0, late_setpoint_periods = 0, caught_up = 0;
  // Paced: each controller cycle of the running node should end inside its own period (its
  // setpoints reach the boards in the period of the feedback they used). Counted at each
  // period's setpoint pump from the controller's status: cycles that ended in a later period
  // (late), and periods whose cycle had not ended (deadline misses).
  std::int64_t late_cycles = 0, missed_cycles = 0, cycles_seen = 0;
  double verdict_at_s = -1.0;
  PlantVerdict verdict = PlantVerdict::kRunning;
  bool one_foot_requested = false;
  ControllerStatus cs{};
  bool controller_done = false;
  std::string failure{};

  std::int64_t wall(std::int64_t bus_ns) const { return wall_ns(o, bus_ns); }
  void run();
  // One-foot balance at the experiment's time (in lockstep the controller asks itself).
  void request_one_foot(double t_s);
  // Lockstep: the period's exchange with the controller process; false (failure says why) when
  // it broke off.
  bool lockstep_period(double t);
  // Paced: the buses pumped through the period, the controller's cycle checked.
  void paced_period(double t, std::int64_t bus0);
  // The period's end: the log, the verdict; false when the run is over.
  bool end_period(double t);
  // After an overrun: the periods it skipped, simulated at once.
  void catch_up(const ReleaseDecision& d);
  // The result and the counts on out; the exit status.
  int report(const char* mode, const RealtimeReport& rt, std::ostream& out, std::ostream& err);
};

void PlantRun::run() {
  release = start_ns;
  for (;;) {
    const double t = t0 + static_cast<double>(k) * static_cast<double>(T) * 1e-9;
    const std::int64_t bus0 = k * T;
    status.publish_time(t);
    if (!lockstep) {
      cs = status.status();
      request_one_foot(t);
    }
    judge->before_period(cs);
    plant->begin_period(t);
    if (lockstep) {
      if (!lockstep_period(t)) break;
    } else {
      paced_period(t, bus0);
    }
    if (!end_period(t)) break;
    ++k;
    if (!lockstep) {
      const ReleaseDecision d = schedule.wait_next();
      release = d.release_ns;
      lateness = monotonic_now_ns() - release;
      catch_up(d);
    }
  }
}

void PlantRun::request_one_foot(double t_s) {
  if (!one_foot_requested && t_s + 0.5 * e.scenario.sim.period_s >= e.one_foot_at_s) {
    status.request(e.stance == model::Foot::kRight ? kRequestOneFoot | kRequestStanceRight
                                                   : kRequestOneFoot);
    one_foot_requested = true;
  }
}

bool PlantRun::lockstep_period(double t) {
  PlantToHost m;
  m.cycle = static_cast<std::uint64_t>(k);
  m.t_s = t;
  m.verdict = static_cast<std::uint32_t>(verdict);
  m.buses = static_cast<std::uint32_t>(topology.buses.size());
  buses.sent_per_bus(m.frames);
  HostToPlant h;
  if (!channel.send(&m, sizeof m) || !channel.receive(&h, sizeof h, kLockstepTimeoutMs)) {
    failure = std::string("lockstep cycle ") + std::to_string(k) + ": " + channel.error();
    return false;
  }
  cs = h.status;
  for (std::size_t b = 0; b < buses.counted.size(); ++b) {
    const auto bus = static_cast<std::size_t>(buses.board_bus[b]);
    if (!buses.counted[b]->wait_received(h.frames[bus], kLockstepTimeoutMs)) {
      failure = "lockstep cycle " + std::to_string(k) + ": board " + std::to_string(b) + " on " +
                topology.buses[bus].interface + " received " +
                std::to_string(buses.counted[b]->received()) + " of the host's " +
                std::to_string(h.frames[bus]) + " frames";
      return false;
    }
  }
  controller_done = h.done != 0;
  return true;
}

void PlantRun::paced_period(double t, std::int64_t bus0) {
  // Wall offsets of the pumps in the period (paced, virtual buses): bus time = wall offset,
  // except ahead of the host's read (bus read_at at wall read_at - lead) and the end (bus T).
  const std::int64_t lead = 300'000, setpoint_pump = T - 140'000;
  const std::int64_t mid_pumps[1] = {200'000};
  buses.pump(bus0);
  // The virtual buses run their wire time through the period; vcan has none (frames are
  // delivered as they are sent), so there the boards only take the host's frames at the
  // setpoint pump: one wake-up per period fewer exposed to the host's timer jitter.
  if (o.mode == SilMode::kPaced) {
    for (const std::int64_t off : mid_pumps) {
      sleep_until_ns(release + wall(off));
      buses.pump(bus0 + off);
    }
    sleep_until_ns(release + wall(read_at - lead));
    const std::int64_t late = monotonic_now_ns() - (release + wall(read_at));
    if (late > 0) ++late_read_pumps;
    worst_read_pump_late = std::max(worst_read_pump_late, late);
    buses.pump(bus0 + read_at);
  }
  sleep_until_ns(release + wall(setpoint_pump));
  const ControllerStatus now = status.status();  // before the pump: its frames are sent
  if (static_cast<NodeState>(now.node_state) == NodeState::kRunning && !plant->on_crane()) {
    const bool done = now.controller_time_s >= t - t0 - 0.25 * e.scenario.sim.period_s;
    const std::int64_t ended = now.cycles - cycles_seen;
    late_cycles += done ? ended - 1 : ended;
    missed_cycles += done ? 0 : 1;
  }
  cycles_seen = now.cycles;
  buses.pump(bus0 + setpoint_pump);
  buses.pump(bus0 + T);
}

bool PlantRun::end_period(double t) {
  plant->end_period(t + static_cast<double>(T) * 1e-9);
  judge->after_period();
  log_record(log, *plant, *judge, lateness);
  const auto node_state = static_cast<NodeState>(cs.node_state);
  if (!plant->on_crane() && node_state == NodeState::kRunning &&
      plant->boards_with_new_setpoint() < model::kNumJoints) {
    ++late_setpoint_periods;
  }
  if (judge->over() && verdict == PlantVerdict::kRunning) {
    // Judged: the robot is at rest on its feet (or on the floor), held by the ground, so
    // the controller's shut-down may idle the boards.
    verdict = judge->result().recovered ? PlantVerdict::kRecovered : PlantVerdict::kNotRecovered;
    status.request(kRequestStop | kRequestSupported);
    verdict_at_s = plant->time_s();
  }
  if (buses.corrupt()) {
    failure = "a shared bus is corrupt, the run stops: " + buses.corruption();
    return false;
  }
  if (!lockstep) controller_done = status.controller_done();
  if (controller_done) return false;
  // The controller stops within a second of the verdict (safe stop, hold, idle).
  if (verdict_at_s >= 0.0 && plant->time_s() > verdict_at_s + 5.0) {
    failure = "the controller did not stop within 5 s of the verdict";
    return false;
  }
  if (stop_requested()) {
    failure = "stopped by a signal";
    return false;
  }
  return true;
}

void PlantRun::catch_up(const ReleaseDecision& d) {
  // Physics does not pause: the periods an overrun skipped are simulated at once (the
  // boards' frames sent and the buses run through each, the host's reads missed), so the
  // simulated time stays on the controller's wall-clock grid.
  for (std::int64_t m = 0; m < d.missed_periods && !judge->over(); ++m, ++k, ++caught_up) {
    const double tm = t0 + static_cast<double>(k) * static_cast<double>(T) * 1e-9;
    status.publish_time(tm);
    request_one_foot(tm);
    judge->before_period(status.status());
    plant->begin_period(tm);
    buses.pump(k * T);
    buses.pump(k * T + T);
    plant->end_period(tm + static_cast<double>(T) * 1e-9);
    judge->after_period();
    log_record(log, *plant, *judge, lateness);
  }
}

int PlantRun::report(const char* mode, const RealtimeReport& rt, std::ostream& out,
                     std::ostream& err) {
  const TelemetryStats ts = log.stop();

  PushResult r = judge->result();
  r.wall_s = 1e-9 * static_cast<double>(monotonic_now_ns() - start_ns);
  r.can.used = true;
  r.can.host_counters = false;  // the controller's report has them
  const std::string how =
      o.mode == SilMode::kPaced
          ? std::string("SIL mode 2: paced, cross-process virtual buses")
          : std::string(o.mode == SilMode::kVcan ? "SIL mode 3: paced" : "SIL mode 4: lockstep") +
                ", SocketCAN " + topology.buses.front().interface + "..";
  r.can.how = how.c_str();
  r.can.buses = static_cast<int>(topology.buses.size());
  r.can.crane_cycles = plant->crane_cycles();
  const double simulated = static_cast<double>(k + 1) * static_cast<double>(T) * 1e-9;
  for (std::size_t b = 0; b < buses.shared.size(); ++b) {
    const firmware_if::VirtualBus& bus = buses.shared[b]->bus();
    r.can.frames += bus.frames_on_wire();
    const double load = static_cast<double>(bus.busy_ns()) * 1e-9 / simulated;
    if (load > r.can.busiest_load) {
      r.can.busiest_load = load;
      r.can.busiest_bus = topology.buses[b].name;
    }
  }
  for (const auto& c : buses.counted) r.can.frames += c->sent() + c->received();
  if (r.can.busiest_bus.empty()) r.can.busiest_bus = "(no wire time on vcan)";
  out << "[sil-plant] " << format_push_result(e, r);
  char buf[768];
  std::snprintf(buf, sizeof buf,
                "[sil-plant] %s: %lld periods (%.3f s simulated) in %.2f s wall; on the crane "
                "%lld periods\n",
                mode, static_cast<long long>(k + 1), simulated, r.wall_s,
                static_cast<long long>(plant->crane_cycles()));
  out << buf;
  if (!lockstep) {
    const ScheduleCounters& sc = schedule.counters();
    std::snprintf(
        buf, sizeof buf,
        "[sil-plant] schedule (lenient): %lld overruns, %lld missed periods, worst lateness "
        "%.1f us, worst wake-up %.1f us; %lld periods simulated at once to catch up; read pump "
        "late %lld times (worst %.1f us); periods running without every board's new "
        "setpoint: %lld\n"
        "[sil-plant] controller cycles: %lld ended after their period (late), %lld periods "
        "whose cycle had not ended (deadline misses)\n",
        static_cast<long long>(sc.overruns), static_cast<long long>(sc.missed_periods),
        1e-3 * static_cast<double>(sc.worst_lateness_ns),
        1e-3 * static_cast<double>(schedule.worst_wakeup_latency_ns()),
        static_cast<long long>(caught_up), static_cast<long long>(late_read_pumps),
        1e-3 * static_cast<double>(std::max<std::int64_t>(worst_read_pump_late, 0)),
        static_cast<long long>(late_setpoint_periods), static_cast<long long>(late_cycles),
        static_cast<long long>(missed_cycles));
    out << buf;
    if (rt.warnings() > 0) {
      out << "[sil-plant] real-time set-up: " << rt.warnings()
          << " step(s) refused (SCHED_FIFO, mlockall: see `icub-controller preflight`)\n";
    }
  } else {
    out << "[sil-plant] periods running without every board's new setpoint: "
        << late_setpoint_periods << "\n";
  }
  if (!o.plant_csv_path.empty()) {
    out << "[sil-plant] truth CSV: " << o.plant_csv_path << " (" << ts.states_written << " rows, "
        << ts.states_dropped << " dropped)\n";
  }
  out << std::flush;
  if (failure.empty() && o.strict_latency && !lockstep && late_cycles > 0) {
    failure = std::to_string(late_cycles) +
              " controller cycle(s) ended after their period: setpoints applied a period "
              "after the feedback they used (--strict-latency)";
  }
  if (!failure.empty()) {
    err << "[sil-plant] error: " << failure << '\n';
    return 2;
  }
  return r.recovered ? 0 : 1;
}

}  // namespace

int sil_plant_command(const SilOptions& o, std::ostream& out, std::ostream& err) {
  const char* mode = sil_detail::mode_name(o.mode);
  try {
    const PushExperiment e = sil_detail::experiment(o);
    const firmware_if::Topology topology = sil_detail::topology(o);
    const std::int64_t T = std::llround(e.scenario.sim.period_s * 1e9);
    const auto read_at = static_cast<std::int64_t>(std::llround(o.read_at_ms * 1e6));
    check_timing(o, T, read_at);
    // Wall time of a bus time offset in the period (the clock stretched by the time scale).
    const auto wall = [&o](std::int64_t bus_ns) { return wall_ns(o, bus_ns); };
    // A stop signal from here on ends the run at its first period, the segments removed.
    install_stop_handlers();
    // The controller's supervisor (paced): the time grid, the experiment's requests, its status.
    SupervisorSegment status(sil_detail::supervisor_segment(o), true);
    PlantBuses buses(o, topology);
    report_reclaimed(status, buses, o, out);
    PlantNodeConfig pc;
    pc.sim = e.scenario.sim;
    pc.sensors = e.scenario.sensors;
    const auto plant = std::make_unique<PlantNode>(
        topology, buses.ports, sim::perturbed_model(model::icub_model(), e.scenario.mismatch), pc);
    const auto judge = std::make_unique<PlantJudge>(e, *plant);
    TelemetryLoggerConfig lc;
    lc.csv_path = o.plant_csv_path;
    lc.csv_header = csv_header<PlantRecord>();
    TelemetryLogger<PlantRecord> log(lc, format_plant);
    const bool lockstep = o.mode == SilMode::kLockstep;
    if (lockstep && o.lockstep_fd < 0) {
      throw std::runtime_error(
          "--mode lockstep: the plant needs --lockstep-fd (run `icub-sil sil "
          "--mode lockstep`, which passes it)");
    }
    LockstepChannel channel(o.lockstep_fd);
    log.start();
    RealtimeReport rt;
    if (!lockstep) {
      RealtimeConfig rc;
      rc.priority = 70;  // below the controller's 80 when permitted
      rt = apply_realtime(rc);
    }

    const double t0 = plant->time_s();
    const std::int64_t start_ns =
        monotonic_now_ns() + static_cast<std::int64_t>(o.start_delay_s * 1e9);
    status.publish_grid(start_ns, t0, wall(T));
    OverrunConfig oc;  // lenient: the host's other load must not end the run
    PeriodicSchedule schedule(wall(T), oc);
    schedule.start(start_ns);
    PlantRun run{.o = o,
                 .e = e,
                 .topology = topology,
                 .T = T,
                 .read_at = read_at,
                 .status = status,
                 .buses = buses,
                 .plant = plant,
                 .judge = judge,
                 .log = log,
                 .channel = channel,
                 .schedule = schedule,
                 .lockstep = lockstep,
                 .t0 = t0,
                 .start_ns = start_ns};
    run.run();
    return run.report(mode, rt, out, err);
  } catch (const std::exception& ex) {
    err << "icub-sil sil-plant: error: " << ex.what() << '\n';
    return 2;
  }
}

}  // namespace icub::hil
