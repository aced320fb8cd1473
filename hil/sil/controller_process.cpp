// The controller process of SIL mode 4, lockstep (hil/sil/sil_modes.hpp); modes 2 and 3 run
// icub-controller.
#include <cmath>
#include <cstdio>
#include <memory>
#include <ostream>
#include <stdexcept>
#include <string>
#include <vector>

#include "firmware_if/socketcan.hpp"
#include "hil/runtime/controller_node.hpp"
#include "hil/runtime/stop_signal.hpp"
#include "hil/runtime/supervisor_link.hpp"
#include "hil/sil/process_link.hpp"
#include "hil/sil/sil_modes.hpp"
#include "hil/sil/sil_setup.hpp"

namespace icub::hil {
namespace {

constexpr int kLockstepTimeoutMs = 30000;

// The experiment on the controller's side in lockstep: one-foot balance at one_foot_at_s of the
// plant's simulated time (the controller's time + t0), the stop once the plant has judged, the
// status out.
class ControllerLink {
 public:
  ControllerLink(const PushExperiment& e, double t0_s)
      : one_foot_at_s_(e.one_foot_at_s),
        stance_(e.stance),
        t0_s_(t0_s),
        half_period_s_(0.5 * e.scenario.sim.period_s) {}

  void before_cycle(ControllerNode& node, double now_s, PlantVerdict verdict) noexcept {
    if (!one_foot_requested_ && now_s + t0_s_ + half_period_s_ >= one_foot_at_s_) {
      node.controller().request_one_foot_balance(stance_);
      one_foot_requested_ = true;
    }
    if (verdict != PlantVerdict::kRunning && !stop_sent_) {
      // The plant has judged: the robot is at rest on its feet (or on the floor), supported by
      // the ground, so the shut-down may idle the boards.
      node.set_supported(true);
      node.request_stop();
      stop_sent_ = true;
    }
  }
  void after_cycle(const ControllerNode& node, double now_s) noexcept {
    status_ = controller_status(node, status_.cycles + 1, now_s);
  }
  const ControllerStatus& status() const noexcept { return status_; }

 private:
  double one_foot_at_s_;
  model::Foot stance_;
  double t0_s_, half_period_s_;
  bool one_foot_requested_ = false, stop_sent_ = false;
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
    if (o.mode != SilMode::kLockstep) {
      throw std::runtime_error(
          std::string("--mode ") + mode +
          ": the controller of SIL modes 2 and 3 is icub-controller itself (`icub-sil sil` "
          "starts it); this process serves the lockstep mode only");
    }
    if (o.lockstep_fd < 0) {
      throw std::runtime_error(
          "--mode lockstep: the controller needs --lockstep-fd (run "
          "`icub-sil sil --mode lockstep`, which passes it)");
    }
    const double t0_s = e.scenario.sim.period_s;
    // One socket per bus, counted for the handshake.
    std::vector<std::unique_ptr<firmware_if::SocketCan>> sockets;
    std::vector<std::unique_ptr<CountingTransport>> counted;
    std::vector<firmware_if::CanTransport*> raw;
    std::vector<std::string> interfaces;
    for (const firmware_if::BusConfig& b : topology.buses) {
      interfaces.push_back(b.interface);
      firmware_if::SocketCanConfig sc;
      sc.interface = b.interface;
      sockets.push_back(std::make_unique<firmware_if::SocketCan>(sc));
      counted.push_back(std::make_unique<CountingTransport>(*sockets.back(), sockets.back()->fd()));
      raw.push_back(counted.back().get());
    }
    ControllerLink link(e, t0_s);
    const control::ControllerConfig cc = experiment_controller_config(e);

    // Lockstep (mode 4): one cycle per plant message, after its frames are in.
    ControllerNode node(topology, raw, model::icub_model(), cc);
    node.set_supported(false);
    LockstepChannel channel(o.lockstep_fd);
    std::int64_t cycles = 0;
    std::string failure;
    bool stop_sent = false;
    install_stop_handlers();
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
      if (stop_requested() && !stop_sent) {  // SIGINT/SIGTERM: the safe stop, as icub-controller
        node.request_stop();
        stop_sent = true;
      }
      link.before_cycle(node, now_s, static_cast<PlantVerdict>(m.verdict));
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
