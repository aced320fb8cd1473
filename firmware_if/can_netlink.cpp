#include "firmware_if/can_netlink.hpp"

#include <cerrno>
#include <cstddef>
#include <cstring>
#include <unistd.h>
#include <vector>

#include <linux/can/netlink.h>
#include <linux/if_link.h>
#include <linux/netlink.h>
#include <linux/rtnetlink.h>
#include <net/if.h>
#include <sys/socket.h>
#include <sys/time.h>

namespace icub::firmware_if {

const char* can_link_state_name(CanLinkState state) noexcept {
  switch (state) {
    case CanLinkState::kUnknown:
      return "unknown";
    case CanLinkState::kErrorActive:
      return "ERROR-ACTIVE";
    case CanLinkState::kErrorWarning:
      return "ERROR-WARNING";
    case CanLinkState::kErrorPassive:
      return "ERROR-PASSIVE";
    case CanLinkState::kBusOff:
      return "BUS-OFF";
    case CanLinkState::kStopped:
      return "STOPPED";
    case CanLinkState::kSleeping:
      return "SLEEPING";
  }
  return "unknown";
}

namespace {

constexpr std::size_t align4(std::size_t n) { return (n + 3U) & ~std::size_t{3}; }

// One netlink attribute: its type (nesting flags removed) and payload.
struct Attribute {
  unsigned type = 0;
  const char* data = nullptr;
  std::size_t size = 0;
};

// Walks the attributes in [p, p + n), calling f(Attribute) for each well-formed one.
template <typename F>
void for_each_attribute(const char* p, std::size_t n, F&& f) {
  while (n >= sizeof(rtattr)) {
    rtattr a;
    std::memcpy(&a, p, sizeof a);
    if (a.rta_len < sizeof(rtattr) || a.rta_len > n) return;
    f(Attribute{static_cast<unsigned>(a.rta_type & NLA_TYPE_MASK), p + align4(sizeof(rtattr)),
                a.rta_len - align4(sizeof(rtattr))});
    const std::size_t step = align4(a.rta_len);
    if (step >= n) return;
    p += step;
    n -= step;
  }
}

template <typename T>
[[nodiscard]] bool read_payload(const Attribute& a, T& out) {
  if (a.size < sizeof(T)) return false;
  std::memcpy(&out, a.data, sizeof(T));
  return true;
}

CanLinkState state_from_kernel(std::uint32_t s) {
  switch (s) {
    case CAN_STATE_ERROR_ACTIVE:
      return CanLinkState::kErrorActive;
    case CAN_STATE_ERROR_WARNING:
      return CanLinkState::kErrorWarning;
    case CAN_STATE_ERROR_PASSIVE:
      return CanLinkState::kErrorPassive;
    case CAN_STATE_BUS_OFF:
      return CanLinkState::kBusOff;
    case CAN_STATE_STOPPED:
      return CanLinkState::kStopped;
    case CAN_STATE_SLEEPING:
      return CanLinkState::kSleeping;
    default:
      return CanLinkState::kUnknown;
  }
}

void parse_can_data(const Attribute& data, CanLinkInfo& info) {
  for_each_attribute(data.data, data.size, [&](const Attribute& a) {
    switch (a.type) {
      case IFLA_CAN_BITTIMING: {
        can_bittiming bt{};
        if (read_payload(a, bt)) {
          info.has_bittiming = true;
          info.bitrate_bps = bt.bitrate;
          info.sample_point_permille = bt.sample_point;
        }
        break;
      }
      case IFLA_CAN_STATE: {
        std::uint32_t s = 0;
        if (read_payload(a, s)) info.state = state_from_kernel(s);
        break;
      }
      case IFLA_CAN_CTRLMODE: {
        can_ctrlmode cm{};
        if (read_payload(a, cm)) {
          info.listen_only = (cm.flags & CAN_CTRLMODE_LISTENONLY) != 0;
          info.loopback = (cm.flags & CAN_CTRLMODE_LOOPBACK) != 0;
        }
        break;
      }
      case IFLA_CAN_RESTART_MS: {
        if (read_payload(a, info.restart_ms)) info.has_restart_ms = true;
        break;
      }
      default:
        break;
    }
  });
}

void parse_link(const char* p, std::size_t n, CanLinkInfo& info) {
  if (n < align4(sizeof(ifinfomsg))) return;
  info.exists = true;
  p += align4(sizeof(ifinfomsg));
  n -= align4(sizeof(ifinfomsg));
  for_each_attribute(p, n, [&](const Attribute& link) {
    if (link.type != IFLA_LINKINFO) return;
    for_each_attribute(link.data, link.size, [&](const Attribute& a) {
      if (a.type == IFLA_INFO_KIND) {
        info.kind.assign(a.data, strnlen(a.data, a.size));
      } else if (a.type == IFLA_INFO_DATA) {
        parse_can_data(a, info);
      }
    });
  });
}

// Closes the descriptor on every return path.
struct Fd {
  int fd;
  ~Fd() {
    if (fd >= 0) ::close(fd);
  }
};

}  // namespace

CanLinkInfo query_can_link(const std::string& interface) {
  CanLinkInfo info;
  if (interface.empty() || interface.size() >= IFNAMSIZ) {
    info.error = "an interface name of 1 to " + std::to_string(IFNAMSIZ - 1) +
                 " characters is expected, found '" + interface + "'";
    return info;
  }
  const Fd sock{::socket(AF_NETLINK, SOCK_RAW | SOCK_CLOEXEC, NETLINK_ROUTE)};
  if (sock.fd < 0) {
    info.error = std::string("cannot open a netlink socket: ") + std::strerror(errno);
    return info;
  }
  timeval timeout{1, 0};
  ::setsockopt(sock.fd, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof timeout);

  // RTM_GETLINK for one interface, named by IFLA_IFNAME.
  std::vector<char> request(align4(NLMSG_HDRLEN) + align4(sizeof(ifinfomsg)) +
                                align4(sizeof(rtattr)) + align4(interface.size() + 1),
                            0);
  nlmsghdr header{};
  header.nlmsg_len = static_cast<std::uint32_t>(request.size());
  header.nlmsg_type = RTM_GETLINK;
  header.nlmsg_flags = NLM_F_REQUEST;
  header.nlmsg_seq = 1;
  ifinfomsg ifi{};
  ifi.ifi_family = AF_UNSPEC;
  rtattr name{};
  name.rta_type = IFLA_IFNAME;
  name.rta_len = static_cast<unsigned short>(align4(sizeof(rtattr)) + interface.size() + 1);
  char* w = request.data();
  std::memcpy(w, &header, sizeof header);
  w += align4(NLMSG_HDRLEN);
  std::memcpy(w, &ifi, sizeof ifi);
  w += align4(sizeof(ifinfomsg));
  std::memcpy(w, &name, sizeof name);
  w += align4(sizeof(rtattr));
  std::memcpy(w, interface.c_str(), interface.size() + 1);

  sockaddr_nl kernel{};
  kernel.nl_family = AF_NETLINK;
  if (::sendto(sock.fd, request.data(), request.size(), 0, reinterpret_cast<sockaddr*>(&kernel),
               sizeof kernel) < 0) {
    info.error = std::string("netlink RTM_GETLINK failed: ") + std::strerror(errno);
    return info;
  }
  std::vector<char> reply(1 << 16);
  const ssize_t got = ::recv(sock.fd, reply.data(), reply.size(), 0);
  if (got < 0) {
    info.error = std::string("no netlink reply: ") + std::strerror(errno);
    return info;
  }
  std::size_t n = static_cast<std::size_t>(got);
  const char* p = reply.data();
  while (n >= sizeof(nlmsghdr)) {
    nlmsghdr h;
    std::memcpy(&h, p, sizeof h);
    if (h.nlmsg_len < sizeof(nlmsghdr) || h.nlmsg_len > n) break;
    const char* payload = p + align4(NLMSG_HDRLEN);
    const std::size_t payload_size = h.nlmsg_len - align4(NLMSG_HDRLEN);
    if (h.nlmsg_type == NLMSG_ERROR) {
      nlmsgerr e{};
      if (payload_size >= sizeof e) std::memcpy(&e, payload, sizeof e);
      if (e.error == -ENODEV) {
        info.error = "no such network interface";
      } else if (e.error != 0) {
        info.error = std::string("netlink: ") + std::strerror(-e.error);
      }
      return info;
    }
    if (h.nlmsg_type == RTM_NEWLINK) {
      parse_link(payload, payload_size, info);
      return info;
    }
    const std::size_t step = align4(h.nlmsg_len);
    if (step >= n) break;
    p += step;
    n -= step;
  }
  info.error = "no link in the netlink reply";
  return info;
}

}  // namespace icub::firmware_if
