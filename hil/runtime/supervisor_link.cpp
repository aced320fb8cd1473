#include "hil/runtime/supervisor_link.hpp"

#include <chrono>
#include <new>
#include <stdexcept>
#include <thread>

#include "control/command.hpp"
#include "hil/runtime/periodic_schedule.hpp"

namespace icub::hil {

namespace {
constexpr std::uint64_t kStatusMagic = 0x6943756253563032ULL;  // "iCubSV02"
}

struct SupervisorSegment::Block {
  std::atomic<std::int64_t> start_ns{0};  // 0 until published
  std::atomic<double> t0_s{0.0};
  std::atomic<std::int64_t> period_ns{0};
  std::atomic<std::uint32_t> node_state{0}, phase{0}, faults{0}, clamped{0};
  std::atomic<double> target_x{0.0}, target_y{0.0}, cp_x{0.0}, cp_y{0.0};
  std::atomic<std::int64_t> cycles{0};
  std::atomic<double> controller_time_s{-1.0};
  std::atomic<double> time_s{0.0};
  std::atomic<std::uint32_t> requests{0};
  std::atomic<std::uint32_t> controller_done{0};
  // The status's sequence (a seqlock): odd while the controller writes it, so that a reader
  // never mixes two cycles' fields.
  std::atomic<std::uint32_t> status_seq{0};
};
static_assert(std::atomic<double>::is_always_lock_free,
              "the supervisor link needs lock-free doubles");

SupervisorSegment::SupervisorSegment(const std::string& name, bool create, double wait_s)
    : name_("/" + name) {
  if (name.empty() || name.find('/') != std::string::npos || name.size() > 200) {
    throw std::runtime_error("supervisor segment '" + name +
                             "': expected one word without '/' (it names the shared memory "
                             "segment /<name>)");
  }
  if (create) {
    segment_ = firmware_if::ShmSegment::create(name_, sizeof(Block));
    block_ = new (segment_.data()) Block;
    segment_.publish(kStatusMagic);
    return;
  }
  attach(wait_s);
}

void SupervisorSegment::attach(double wait_s) {
  const std::int64_t until = monotonic_now_ns() + static_cast<std::int64_t>(wait_s * 1e9);
  std::string detail;
  for (;;) {
    const firmware_if::ShmAttach a =
        firmware_if::ShmSegment::attach(name_, sizeof(Block), kStatusMagic, segment_, detail);
    if (a == firmware_if::ShmAttach::kOk) break;
    if (monotonic_now_ns() > until) {
      if (a == firmware_if::ShmAttach::kAbsent) {
        throw std::runtime_error(name_ + ": no supervisor created this segment within " +
                                 std::to_string(wait_s) + " s (start the supervisor first)");
      }
      if (a == firmware_if::ShmAttach::kOwnerDead) {
        throw std::runtime_error(name_ + ": " + detail + "; no live supervisor within " +
                                 std::to_string(wait_s) + " s (start the supervisor first)");
      }
      throw std::runtime_error(name_ + ": not a supervisor segment of this version (" + detail +
                               ")");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  (void)segment_.claim_slot(0, "the controller");
  block_ = static_cast<Block*>(segment_.data());
}

SupervisorSegment::~SupervisorSegment() = default;

void SupervisorSegment::publish_grid(std::int64_t start_ns, double t0_s,
                                     std::int64_t period_ns) noexcept {
  block_->t0_s.store(t0_s, std::memory_order_relaxed);
  block_->period_ns.store(period_ns, std::memory_order_relaxed);
  block_->start_ns.store(start_ns, std::memory_order_release);
}

bool SupervisorSegment::wait_grid(double wait_s, std::int64_t& start_ns, double& t0_s,
                                  std::int64_t& period_ns) const noexcept {
  const std::int64_t until = monotonic_now_ns() + static_cast<std::int64_t>(wait_s * 1e9);
  while ((start_ns = block_->start_ns.load(std::memory_order_acquire)) == 0) {
    if (monotonic_now_ns() > until) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  t0_s = block_->t0_s.load(std::memory_order_relaxed);
  period_ns = block_->period_ns.load(std::memory_order_relaxed);
  return true;
}

void SupervisorSegment::publish_status(const ControllerStatus& s) noexcept {
  Block& b = *block_;
  const std::uint32_t seq = b.status_seq.load(std::memory_order_relaxed);
  b.status_seq.store(seq + 1, std::memory_order_relaxed);
  std::atomic_thread_fence(std::memory_order_release);
  b.node_state.store(s.node_state, std::memory_order_relaxed);
  b.faults.store(s.faults, std::memory_order_relaxed);
  b.clamped.store(s.step_clamped, std::memory_order_relaxed);
  b.target_x.store(s.step_target_xy[0], std::memory_order_relaxed);
  b.target_y.store(s.step_target_xy[1], std::memory_order_relaxed);
  b.cp_x.store(s.capture_point_xy[0], std::memory_order_relaxed);
  b.cp_y.store(s.capture_point_xy[1], std::memory_order_relaxed);
  b.cycles.store(s.cycles, std::memory_order_relaxed);
  b.controller_time_s.store(s.controller_time_s, std::memory_order_relaxed);
  b.phase.store(s.phase, std::memory_order_relaxed);
  b.status_seq.store(seq + 2, std::memory_order_release);
}

ControllerStatus SupervisorSegment::status() const noexcept {
  const Block& b = *block_;
  ControllerStatus s;
  // Retried while the controller is writing; bounded, should it have died in the middle.
  for (int attempt = 0; attempt < 10000; ++attempt) {
    const std::uint32_t before = b.status_seq.load(std::memory_order_acquire);
    read_status(b, s);
    std::atomic_thread_fence(std::memory_order_acquire);
    if ((before & 1u) == 0 && b.status_seq.load(std::memory_order_relaxed) == before) break;
  }
  return s;
}

void SupervisorSegment::read_status(const Block& b, ControllerStatus& s) noexcept {
  s.phase = b.phase.load(std::memory_order_relaxed);
  s.node_state = b.node_state.load(std::memory_order_relaxed);
  s.faults = b.faults.load(std::memory_order_relaxed);
  s.step_clamped = b.clamped.load(std::memory_order_relaxed);
  s.step_target_xy[0] = b.target_x.load(std::memory_order_relaxed);
  s.step_target_xy[1] = b.target_y.load(std::memory_order_relaxed);
  s.capture_point_xy[0] = b.cp_x.load(std::memory_order_relaxed);
  s.capture_point_xy[1] = b.cp_y.load(std::memory_order_relaxed);
  s.cycles = b.cycles.load(std::memory_order_relaxed);
  s.controller_time_s = b.controller_time_s.load(std::memory_order_relaxed);
}

void SupervisorSegment::publish_time(double t_s) noexcept {
  block_->time_s.store(t_s, std::memory_order_release);
}
double SupervisorSegment::time() const noexcept {
  return block_->time_s.load(std::memory_order_acquire);
}

void SupervisorSegment::request(std::uint32_t bits) noexcept {
  block_->requests.fetch_or(bits, std::memory_order_acq_rel);
}
std::uint32_t SupervisorSegment::requests() const noexcept {
  return block_->requests.load(std::memory_order_acquire);
}
void SupervisorSegment::set_controller_done() noexcept {
  block_->controller_done.store(1, std::memory_order_release);
}
bool SupervisorSegment::controller_done() const noexcept {
  return block_->controller_done.load(std::memory_order_acquire) != 0;
}

ControllerStatus controller_status(const ControllerNode& node, std::int64_t cycles,
                                   double now_s) noexcept {
  const control::Command& c = node.command();
  const control::ControllerDiagnostics& d = node.controller().diagnostics();
  ControllerStatus s;
  s.node_state = static_cast<std::uint32_t>(node.state());
  s.phase = static_cast<std::uint32_t>(c.phase);
  s.faults = c.faults;
  s.step_clamped = d.step_clamped ? 1 : 0;
  s.step_target_xy[0] = d.step_target_W.x();
  s.step_target_xy[1] = d.step_target_W.y();
  s.capture_point_xy[0] = d.capture_point_at_touchdown_W.x();
  s.capture_point_xy[1] = d.capture_point_at_touchdown_W.y();
  s.cycles = cycles;
  s.controller_time_s = now_s;
  return s;
}

void SupervisorHook::before_cycle(ControllerNode& node, double) noexcept {
  const std::uint32_t r = segment_->requests();
  if ((r & kRequestOneFoot) != 0 && !one_foot_sent_) {
    node.controller().request_one_foot_balance((r & kRequestStanceRight) != 0 ? model::Foot::kRight
                                                                              : model::Foot::kLeft);
    one_foot_sent_ = true;
  }
  // Supported only ever turns on: the run's own --supported stays, and a late bit still counts.
  if ((r & kRequestSupported) != 0) node.set_supported(true);
  if ((r & kRequestStop) != 0 && !stop_sent_) {
    node.request_stop();
    stop_sent_ = true;
  }
}

void SupervisorHook::after_cycle(const ControllerNode& node, double now_s) noexcept {
  segment_->publish_status(controller_status(node, ++cycles_, now_s));
}

}  // namespace icub::hil
