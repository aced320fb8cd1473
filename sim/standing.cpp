#include "sim/standing.hpp"

#include <cmath>
#include <cstdio>

#include "sim/simulator.hpp"

namespace icub::sim {
namespace {

constexpr double kEps = 1e-9;

std::uint32_t fall_bit(FallReason reason) noexcept {
  switch (reason) {
    case FallReason::kBaseLow:
      return kNotStandingBaseLow;
    case FallReason::kBaseTilted:
      return kNotStandingBaseTilted;
    case FallReason::kLinkTouching:
      return kNotStandingLinkTouching;
    case FallReason::kNone:
      break;
  }
  return 0;
}

}  // namespace

const char* standing_support_name(StandingSupport s) noexcept {
  switch (s) {
    case StandingSupport::kNone:
      return "no support";
    case StandingSupport::kTwoFeet:
      return "two feet";
    case StandingSupport::kLeftFoot:
      return "the left foot";
    case StandingSupport::kRightFoot:
      return "the right foot";
  }
  return "?";
}

StandingMonitor::StandingMonitor(const StandingConfig& config) noexcept : config_(config) {}

void StandingMonitor::reset() noexcept {
  status_ = StandingStatus{};
  first_s_ = -1.0;
  head_ = size_ = 0;
}

void StandingMonitor::push_speed(double t_s, double speed_mps) noexcept {
  // Keep the maxima of the window: drop the newer ones this sample dominates, then the old ones.
  while (size_ > 0) {
    const Peak& back = peaks_[static_cast<std::size_t>((head_ + size_ - 1) % kCapacity)];
    if (back.speed_mps > speed_mps) break;
    --size_;
  }
  if (size_ == kCapacity) {
    head_ = (head_ + 1) % kCapacity;
    --size_;
  }
  peaks_[static_cast<std::size_t>((head_ + size_) % kCapacity)] = {t_s, speed_mps};
  ++size_;
  while (size_ > 0 &&
         peaks_[static_cast<std::size_t>(head_)].t_s < t_s - config_.speed_window_s - kEps) {
    head_ = (head_ + 1) % kCapacity;
    --size_;
  }
}

const StandingStatus& StandingMonitor::update(const StandingSample& x) noexcept {
  StandingStatus& s = status_;
  const bool was_standing = s.standing;
  if (first_s_ < 0.0) first_s_ = x.time_s;
  s.time_s = x.time_s;
  s.watched_s = x.time_s - first_s_;
  s.fall = x.fall;
  std::uint32_t why = 0;
  if (!x.finite) why |= kNotStandingDiverged;
  if (x.fall.fallen) why |= fall_bit(x.fall.reason);

  const double min_load = config_.min_foot_load_fraction;
  bool loaded[2];
  for (std::size_t f = 0; f < 2; ++f) {
    s.foot_load_fraction[f] = x.weight_N > 0.0 ? x.foot_load_N[f] / x.weight_N : 0.0;
    loaded[f] = s.foot_load_fraction[f] >= min_load;
  }
  if (loaded[0] && loaded[1]) {
    s.support = StandingSupport::kTwoFeet;
  } else if (loaded[0] && !x.foot_touching[1]) {
    s.support = StandingSupport::kLeftFoot;
  } else if (loaded[1] && !x.foot_touching[0]) {
    s.support = StandingSupport::kRightFoot;
  } else {
    s.support = StandingSupport::kNone;
    why |= loaded[0] || loaded[1] ? kNotStandingFootUnloaded : kNotStandingNoSupport;
  }

  // A non-finite speed counts as fast.
  const double speed = std::isfinite(x.com_speed_mps) ? x.com_speed_mps : 1e9;
  s.com_speed_mps = x.com_speed_mps;
  push_speed(x.time_s, speed);
  if (!(speed < config_.max_com_speed_mps)) s.last_fast_s = x.time_s;
  s.window_max_speed_mps = size_ > 0 ? peaks_[static_cast<std::size_t>(head_)].speed_mps : 0.0;
  const double window_start = x.time_s - config_.speed_window_s;
  if (s.last_fast_s >= 0.0 && s.last_fast_s >= window_start - kEps) why |= kNotStandingMoving;
  if (s.watched_s + kEps < config_.speed_window_s) why |= kNotStandingTooShort;

  s.why_not = why;
  s.standing = why == 0;
  if (!s.standing) {
    s.standing_since_s = -1.0;
  } else if (!was_standing) {
    s.standing_since_s = x.time_s;
  }
  return s;
}

StandingSample standing_sample(const Simulator& sim, const model::Data& data,
                               const FallThresholds& fall) noexcept {
  StandingSample x;
  const SimState& st = sim.state();
  x.time_s = st.time_s;
  x.finite =
      st.q.allFinite() && st.v.allFinite() && data.p_WCom.allFinite() && data.v_WCom.allFinite();
  x.fall = detect_fall(sim.model(), data, fall);
  for (int k = 0; k < kNumContacts; ++k) {
    const auto f = static_cast<std::size_t>(k / 4);
    x.foot_load_N[f] += st.contacts[static_cast<std::size_t>(k)].force_W.z();
    x.foot_touching[f] = x.foot_touching[f] || st.contacts[static_cast<std::size_t>(k)].in_contact;
  }
  x.weight_N = sim.model().total_mass_kg * sim.model().gravity_W.norm();
  x.com_speed_mps = data.v_WCom.head<2>().norm();
  return x;
}

const StandingStatus& StandingMonitor::update(const Simulator& sim,
                                              const model::Data& data) noexcept {
  return update(standing_sample(sim, data, config_.fall));
}

std::string standing_why_not_names(std::uint32_t why_not) {
  static constexpr const char* kNames[] = {"diverged (non-finite state)",
                                           "base low",
                                           "base tilted",
                                           "a link touching the ground",
                                           "a foot touching but not loaded",
                                           "no foot loaded",
                                           "CoM moving",
                                           "watched too short"};
  std::string out;
  for (int b = 0; b < 8; ++b) {
    if ((why_not & (1u << b)) == 0) continue;
    if (!out.empty()) out += ", ";
    out += kNames[b];
  }
  return out;
}

std::string describe_standing(const StandingStatus& s, const StandingConfig& c) {
  char buf[512];
  const double pct_l = 100.0 * s.foot_load_fraction[0], pct_r = 100.0 * s.foot_load_fraction[1];
  if (s.time_s < 0.0) return "not judged (no sample)";
  if (s.standing) {
    std::snprintf(buf, sizeof buf,
                  "standing on %s since %.3f s (left %.0f%%, right %.0f%% of the weight; CoM "
                  "%.2f mm/s, at most %.2f mm/s over the last %.1f s)",
                  standing_support_name(s.support), s.standing_since_s, pct_l, pct_r,
                  1e3 * s.com_speed_mps, 1e3 * s.window_max_speed_mps, c.speed_window_s);
    return buf;
  }
  std::string out = "not standing: " + standing_why_not_names(s.why_not);
  if (s.why_not & kNotStandingMoving) {
    std::snprintf(buf, sizeof buf,
                  " (%.2f mm/s at most over the last %.1f s, %.2f mm/s now; the last sample at "
                  "or above %.1f mm/s at %.3f s)",
                  1e3 * s.window_max_speed_mps, c.speed_window_s, 1e3 * s.com_speed_mps,
                  1e3 * c.max_com_speed_mps, s.last_fast_s);
    out += buf;
  }
  if (s.why_not & (kNotStandingFootUnloaded | kNotStandingNoSupport)) {
    std::snprintf(buf, sizeof buf, " (left %.1f%%, right %.1f%% of the weight; at least %.0f%%)",
                  pct_l, pct_r, 100.0 * c.min_foot_load_fraction);
    out += buf;
  }
  if (s.why_not & (kNotStandingBaseLow | kNotStandingBaseTilted)) {
    std::snprintf(buf, sizeof buf, " (base %.3f m high, tilted %.1f deg)", s.fall.base_height_m,
                  s.fall.tilt_deg);
    out += buf;
  }
  if (s.why_not & kNotStandingTooShort) {
    std::snprintf(buf, sizeof buf, " (%.3f s of the %.1f s window)", s.watched_s, c.speed_window_s);
    out += buf;
  }
  return out;
}

}  // namespace icub::sim
