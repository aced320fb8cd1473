// The controller process of SIL modes 2-4 (hil/sil/sil_modes.hpp).
#include <cmath>
#include <cstdio>
#include <memory>
#include <ostream>
#include <stdexcept>
#include <string>
#include <vector>

#include "firmware_if/shared_bus.hpp"
#include "firmware_if/socketcan.hpp"
#include "hil/runtime/controller_node.hpp"
#include "hil/runtime/periodic_schedule.hpp"
#include "hil/runtime/realtime_runner.hpp"
#include "hil/sil/sil_modes.hpp"
#include "hil/sil/sil_setup.hpp"
#include "hil/sil/process_link.hpp"
#include "hil/runtime/stop_signal.hpp"

namespace icub::hil {
namespace {

constexpr int kLockstepTimeoutMs = 30000;

// The experiment on the controller's side: one-foot balance at one_foot_at_s of the plant's
// simulated time (published by the plant when paced; the controller's time + t0 in lockstep),
// the stop once the plant has judged; the status out.
class ControllerLink final : public RunnerHook {
 public:
  ControllerLink(const PushExperiment& e, double t0_s, SilStatusSegment* segment)
      : one_foot_at_s_(e.one_foot_at_s),
        t0_s_(t0_s),
        half_period_s_(0.5 * e.scenario.sim.period_s),
        segment_(segment) {}

  void before_cycle(ControllerNode& node, double now_s) noexcept override {
    // The plant's time (its period started 0.7 ms ago); in lockstep it is now_s + t0.
    const double plant_s = segment_ != nullptr ? segment_->plant_time() : now_s + t0_s_;
    if (!one_foot_requested_ && plant_s + half_period_s_ >= one_foot_at_s_) {
      node.controller().request_one_foot_balance();
      one_foot_requested_ = true;
    }
    if (segment_ != nullptr) verdict_ = segment_->verdict();
    if (verdict_ != PlantVerdict::kRunning && !stop_sent_) {
      // The plant has judged: the robot is at rest on its feet (or on the floor), supported by
      // the ground, so the shut-down may idle the boards.
      node.set_supported(true);
      node.request_stop();
      stop_sent_ = true;
    }
  }
  void after_cycle(const ControllerNode& node, double) noexcept override {
    const control::Command& c = node.command();
    const control::ControllerDiagnostics& d = node.controller().diagnostics();
    status_.node_state = static_cast<std::uint32_t>(node.state());
    status_.phase = static_cast<std::uint32_t>(c.phase);
    status_.faults = c.faults;
    status_.step_clamped = d.step_clamped ? 1 : 0;
    status_.step_target_xy[0] = d.step_target_W.x();
    status_.step_target_xy[1] = d.step_target_W.y();
    status_.capture_point_xy[0] = d.capture_point_at_touchdown_W.x();
    status_.capture_point_xy[1] = d.capture_point_at_touchdown_W.y();
    ++status_.cycles;
    if (segment_ != nullptr) segment_->publish_status(status_);
  }
  void set_verdict(PlantVerdict v) noexcept { verdict_ = v; }
  const ControllerStatus& status() const noexcept { return status_; }

 private:
  double one_foot_at_s_, t0_s_, half_period_s_;
  SilStatusSegment* segment_;
  bool one_foot_requested_ = false, stop_sent_ = false;
  PlantVerdict verdict_ = PlantVerdict::kRunning;
  ControllerStatus status_;
};

void print_host_counters(std::ostream& out, const ControllerNode& node, std::size_t buses) {
  std::uint64_t setpoints = 0, rejected = 0, unknown = 0, failures = 0;
  for (std::size_t b = 0; b < buses; ++b) {
    const firmware_if::BusCounters& n = node.interface().counters(static_cast<int>(b));
    setpoints += n.setpoint_frames;
    rejected += n.decode.rejected();
    unknown += n.unknown_source;
    failures += n.send_failures;
  }
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "  host: %llu setpoint frames, %llu rejected, %llu from unknown sources, %llu "
                "send failures\n",
                static_cast<unsigned long long>(setpoints),
                static_cast<unsigned long long>(rejected), static_cast<unsigned long long>(unknown),
                static_cast<unsigned long long>(failures));
  out << buf;
}

}  // namespace

int sil_controller_command(const SilOptions& o, std::ostream& out, std::ostream& err) {
  const char* mode = sil_detail::mode_name(o.mode);
  try {
    const PushExperiment e = sil_detail::experiment(o);
    const firmware_if::Topology topology = sil_detail::topology(o);
    const bool lockstep = o.mode == SilMode::kLockstep;
    if (lockstep && o.lockstep_fd < 0) {
      throw std::runtime_error(
          "--mode lockstep: the controller needs --lockstep-fd (run "
          "`icub-sil sil --mode lockstep`, which passes it)");
    }
    std::unique_ptr<SilStatusSegment> segment;
    std::int64_t start_ns = 0, period_ns = 1'000'000;
    double t0_s = e.scenario.sim.period_s;
    if (!lockstep) {
      segment = std::make_unique<SilStatusSegment>(o.session, false, 20.0);
      if (!segment->wait_start(20.0, start_ns, t0_s, period_ns)) {
        throw std::runtime_error(segment->name() + ": the plant published no start time in 20 s");
      }
    }
    // The host's transports: the shared virtual buses, or one socket per bus.
    std::vector<std::unique_ptr<firmware_if::SharedBusPort>> shared;
    std::vector<std::unique_ptr<firmware_if::SocketCan>> sockets;
    std::vector<std::unique_ptr<CountingTransport>> counted;
    std::vector<firmware_if::CanTransport*> raw;
    std::vector<std::string> interfaces;
    for (const firmware_if::BusConfig& b : topology.buses) {
      interfaces.push_back(b.interface);
      if (o.mode == SilMode::kPaced) {
        shared.push_back(
            std::make_unique<firmware_if::SharedBusPort>(sil_detail::bus_segment(o, b), "host"));
        raw.push_back(shared.back().get());
      } else {
        firmware_if::SocketCanConfig sc;
        sc.interface = b.interface;
        sockets.push_back(std::make_unique<firmware_if::SocketCan>(sc));
        counted.push_back(
            std::make_unique<CountingTransport>(*sockets.back(), sockets.back()->fd()));
        raw.push_back(counted.back().get());
      }
    }
    ControllerLink link(e, t0_s, segment.get());
    const control::ControllerConfig cc = experiment_controller_config(e);

    if (!lockstep) {
      RunnerConfig rc;
      rc.period_ns = period_ns;
      rc.start_ns = start_ns + static_cast<std::int64_t>(std::llround(o.read_at_ms * 1e6));
      rc.duration_s = e.max_duration_s + 5.0;  // a watchdog: the plant's verdict stops it first
      rc.exit_holding_after_s = 1.0;
      rc.csv_path = o.csv_path;
      rc.candump_path = o.candump_path;
      rc.hook = &link;
      rc.progress = o.progress ? &err : nullptr;
      RealtimeRunner runner(rc, interfaces);
      std::vector<firmware_if::CanTransport*> wrapped;
      for (std::size_t b = 0; b < raw.size(); ++b) {
        wrapped.push_back(runner.wrap(*raw[b], static_cast<int>(b)));
      }
      ControllerNode node(topology, wrapped, model::icub_model(), cc);
      if (monotonic_now_ns() > rc.start_ns) {
        err << "[sil-controller] warning: configured after the plant's start; the first periods "
               "are late (raise --start-delay)\n";
      }
      const RunnerReport r = runner.run(node);
      segment->set_controller_done();
      out << "[sil-controller] " << mode << ": ";
      print_runner_report(out, r);
      print_host_counters(out, node, raw.size());
      if (!o.csv_path.empty()) out << "[sil-controller] state CSV: " << o.csv_path << '\n';
      if (!o.candump_path.empty()) out << "[sil-controller] candump: " << o.candump_path << '\n';
      out << std::flush;
      return r.final_state == NodeState::kStopped ? 0 : 1;
    }

    // Lockstep (mode 4): one cycle per plant message, after its frames are in.
    ControllerNode node(topology, raw, model::icub_model(), cc);
    node.set_supported(false);
    LockstepChannel channel(o.lockstep_fd);
    std::int64_t cycles = 0;
    std::string failure;
    for (;;) {
      PlantToHost m;
      if (!channel.receive(&m, sizeof m, kLockstepTimeoutMs)) {
        failure = std::string("lockstep: ") + channel.error();
        break;
      }
      for (std::size_t b = 0; b < counted.size(); ++b) {
        if (!counted[b]->wait_received(m.frames[b], kLockstepTimeoutMs)) {
          failure = "lockstep cycle " + std::to_string(m.cycle) + ": " + interfaces[b] +
                    " received " + std::to_string(counted[b]->received()) + " of the boards' " +
                    std::to_string(m.frames[b]) + " frames";
          break;
        }
      }
      if (!failure.empty()) break;
      const double now_s = m.t_s - t0_s;
      link.set_verdict(static_cast<PlantVerdict>(m.verdict));
      link.before_cycle(node, now_s);
      const NodeState s = node.cycle(now_s);
      link.after_cycle(node, now_s);
      ++cycles;
      HostToPlant h;
      h.cycle = m.cycle;
      h.done = s == NodeState::kStopped || s == NodeState::kFailed;
      h.buses = static_cast<std::uint32_t>(counted.size());
      for (std::size_t b = 0; b < counted.size(); ++b) h.frames[b] = counted[b]->sent();
      h.status = link.status();
      if (!channel.send(&h, sizeof h)) {
        failure = std::string("lockstep: ") + channel.error();
        break;
      }
      if (h.done) break;
    }
    char buf[256];
    std::snprintf(buf, sizeof buf, "[sil-controller] %s: %lld cycles; final state %s\n", mode,
                  static_cast<long long>(cycles), node_state_name(node.state()));
    out << buf;
    print_host_counters(out, node, raw.size());
    out << std::flush;
    if (node.state() == NodeState::kFailed) out << "  error: " << node.error() << '\n';
    if (!failure.empty()) {
      err << "[sil-controller] error: " << failure << '\n';
      return 2;
    }
    return node.state() == NodeState::kStopped ? 0 : 1;
  } catch (const std::exception& ex) {
    err << "icub-sil sil-controller: error: " << ex.what() << '\n';
    return 2;
  }
}

}  // namespace icub::hil
