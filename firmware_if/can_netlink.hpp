// A CAN interface's link settings as the kernel reports them over rtnetlink (RTM_GETLINK:
// IFLA_LINKINFO -> IFLA_INFO_KIND, IFLA_INFO_DATA -> IFLA_CAN_BITTIMING, IFLA_CAN_STATE,
// IFLA_CAN_CTRLMODE): what `ip -details link show can0` prints. sysfs has no bit timing, so the
// pre-flight checks (hil/runtime/preflight.hpp) read the bitrate here. Configure time only
// (allocates); never throws: a failed query says why in `error`. With <linux/can/netlink.h> this is
// the second file allowed a CAN kernel header (tests/architecture/check_layering.cmake).
#pragma once

#include <cstdint>
#include <string>

namespace icub::firmware_if {

// The CAN controller's error state (enum can_state of <linux/can/netlink.h>).
enum class CanLinkState : std::uint8_t {
  kUnknown,  // not reported (virtual CAN, or not a CAN link)
  kErrorActive,
  kErrorWarning,
  kErrorPassive,
  kBusOff,
  kStopped,  // the interface is down
  kSleeping,
};
const char* can_link_state_name(CanLinkState state) noexcept;

struct CanLinkInfo {
  bool exists = false;  // the kernel knows the interface
  // IFLA_INFO_KIND: "can" (a CAN controller driven by can-dev), "vcan", "vxcan"; empty when the
  // link reports no kind (loopback, a physical Ethernet device, ...).
  std::string kind;
  bool has_bittiming = false;     // IFLA_CAN_BITTIMING present (real CAN controllers)
  std::uint32_t bitrate_bps = 0;  // 0: no bitrate configured yet
  std::uint32_t sample_point_permille = 0;
  CanLinkState state = CanLinkState::kUnknown;
  bool listen_only = false;  // CAN_CTRLMODE_LISTENONLY: the host cannot transmit
  bool loopback = false;     // CAN_CTRLMODE_LOOPBACK
  bool has_restart_ms = false;
  std::uint32_t restart_ms = 0;  // automatic restart after bus-off (0: none)
  std::string error;             // non-empty: the query failed (exists says whether it was there)

  bool is_virtual() const noexcept { return kind == "vcan" || kind == "vxcan"; }
};

// Asks the kernel about `interface` (can0, vcan0, ...). No such interface: exists false and
// error "no such network interface". Works on any Linux kernel (rtnetlink), with or without CAN.
CanLinkInfo query_can_link(const std::string& interface);

}  // namespace icub::firmware_if
