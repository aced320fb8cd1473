#include "firmware_if/socketcan.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <ctime>
#include <fcntl.h>
#include <stdexcept>
#include <unistd.h>

#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/uio.h>

namespace icub::firmware_if {

namespace {

constexpr std::size_t kControlBytes =
    CMSG_SPACE(sizeof(timespec)) + CMSG_SPACE(sizeof(std::uint32_t));

[[noreturn]] void fail(const std::string& iface, const std::string& what) {
  throw std::runtime_error(iface + ": " + what);
}

std::string errno_text(int e) { return std::strerror(e); }

// The fields checked before any system call.
void check_config(const SocketCanConfig& c) {
  const std::string& name = c.interface;
  if (name.empty() || name.size() >= IFNAMSIZ) {
    fail(name.empty() ? "(no interface)" : name,
         "an interface name of 1 to " + std::to_string(IFNAMSIZ - 1) + " characters is expected");
  }
  if (!(std::isfinite(c.time_scale) && c.time_scale > 0.0)) {
    fail(name, "time_scale: expected a finite number > 0, got " + std::to_string(c.time_scale));
  }
}

std::int64_t realtime_now_ns() noexcept {
  timespec ts{};
  ::clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

}  // namespace

struct SocketCan::Buffers {
  std::array<can_frame, kBatch> tx{}, rx{};
  std::array<iovec, kBatch> tx_iov{}, rx_iov{};
  std::array<mmsghdr, kBatch> tx_msg{}, rx_msg{};
  struct alignas(cmsghdr) Control {
    char bytes[kControlBytes];
  };
  std::array<Control, kBatch> control{};
};

bool kernel_has_can() noexcept {
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) return false;
  ::close(fd);
  return true;
}

SocketCan::SocketCan(const SocketCanConfig& config) : config_(config) {
  const std::string& name = config_.interface;
  check_config(config_);
  origin_ns_ = realtime_now_ns();
  fd_ = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd_ < 0) {
    const int e = errno;
    if (e == EAFNOSUPPORT || e == EPROTONOSUPPORT) {
      fail(name,
           "this kernel has no CAN support (socket(PF_CAN, SOCK_RAW, CAN_RAW): " + errno_text(e) +
               "): load the can and can-raw modules, or run the SIL on the user-space virtual bus");
    }
    fail(name, "socket(PF_CAN, SOCK_RAW, CAN_RAW) failed: " + errno_text(e));
  }
  try {
    ifreq ifr{};
    std::memcpy(ifr.ifr_name, name.c_str(), name.size() + 1);
    if (::ioctl(fd_, SIOCGIFINDEX, &ifr) < 0) {
      const int e = errno;
      if (e == ENODEV) {
        fail(name,
             "no such network interface (a virtual one: ip link add dev " + name +
                 " type vcan; otherwise check the topology's interface name and the CAN driver)");
      }
      fail(name, "SIOCGIFINDEX failed: " + errno_text(e));
    }
    const int index = ifr.ifr_ifindex;
    if (::ioctl(fd_, SIOCGIFFLAGS, &ifr) < 0)
      fail(name, "SIOCGIFFLAGS failed: " + errno_text(errno));
    if ((ifr.ifr_flags & IFF_UP) == 0) {
      fail(name, "the interface is down (ip link set " + name +
                     " up; a real controller also needs its bitrate: ip link set " + name +
                     " type can bitrate 1000000)");
    }

    // Identifier filters: exact identifiers and whole classes; standard data frames only.
    std::vector<can_filter> filters;
    for (const std::uint16_t id : config_.accept_ids) {
      filters.push_back(
          {static_cast<canid_t>(id & CAN_SFF_MASK), CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG});
    }
    for (const std::uint8_t c : config_.accept_classes) {
      filters.push_back(
          {static_cast<canid_t>((c & 0x7u) << 8), 0x700u | CAN_EFF_FLAG | CAN_RTR_FLAG});
    }
    if (!filters.empty() &&
        ::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FILTER, filters.data(),
                     static_cast<socklen_t>(filters.size() * sizeof(can_filter))) < 0) {
      fail(name, "CAN_RAW_FILTER failed: " + errno_text(errno));
    }
    const can_err_mask_t errors = CAN_ERR_BUSOFF | CAN_ERR_CRTL | CAN_ERR_LOSTARB |
                                  CAN_ERR_RESTARTED | CAN_ERR_TX_TIMEOUT | CAN_ERR_BUSERROR;
    if (::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &errors, sizeof errors) < 0) {
      fail(name, "CAN_RAW_ERR_FILTER failed: " + errno_text(errno));
    }
    const int own = config_.receive_own ? 1 : 0;
    if (::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_RECV_OWN_MSGS, &own, sizeof own) < 0) {
      fail(name, "CAN_RAW_RECV_OWN_MSGS failed: " + errno_text(errno));
    }
    const int on = 1;
    if (::setsockopt(fd_, SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof on) < 0) {
      fail(name, "SO_TIMESTAMPNS failed: " + errno_text(errno));
    }
    if (::setsockopt(fd_, SOL_SOCKET, SO_RXQ_OVFL, &on, sizeof on) < 0) {
      fail(name, "SO_RXQ_OVFL failed: " + errno_text(errno));
    }
    if (config_.receive_buffer_bytes > 0 &&
        ::setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &config_.receive_buffer_bytes, sizeof(int)) < 0) {
      fail(name, "SO_RCVBUF failed: " + errno_text(errno));
    }
    sockaddr_can addr{};
    addr.can_family = AF_CAN;
    addr.can_ifindex = index;
    if (::bind(fd_, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) < 0) {
      fail(name, "bind failed: " + errno_text(errno));
    }

    buffers_ = new Buffers;
    for (int k = 0; k < kBatch; ++k) {
      const auto u = static_cast<std::size_t>(k);
      buffers_->tx_iov[u] = {&buffers_->tx[u], sizeof(can_frame)};
      buffers_->tx_msg[u].msg_hdr.msg_iov = &buffers_->tx_iov[u];
      buffers_->tx_msg[u].msg_hdr.msg_iovlen = 1;
      buffers_->rx_iov[u] = {&buffers_->rx[u], sizeof(can_frame)};
      buffers_->rx_msg[u].msg_hdr.msg_iov = &buffers_->rx_iov[u];
      buffers_->rx_msg[u].msg_hdr.msg_iovlen = 1;
    }
  } catch (...) {
    ::close(fd_);
    fd_ = -1;
    delete buffers_;
    buffers_ = nullptr;
    throw;
  }
}

SocketCan::~SocketCan() {
  if (fd_ >= 0) ::close(fd_);
  delete buffers_;
}

std::int64_t SocketCan::scaled(std::int64_t realtime_ns) const noexcept {
  if (config_.time_scale == 1.0) return realtime_ns;
  return origin_ns_ +
         std::llround(static_cast<double>(realtime_ns - origin_ns_) / config_.time_scale);
}

std::int64_t SocketCan::receive_clock_ns() const noexcept { return scaled(realtime_now_ns()); }

int SocketCan::send(std::span<const CanFrame> frames) noexcept {
  Buffers& b = *buffers_;
  const int total = static_cast<int>(frames.size());
  int queued = 0;
  while (queued < total) {
    const int n = std::min(kBatch, total - queued);
    for (int k = 0; k < n; ++k) {
      const CanFrame& f = frames[static_cast<std::size_t>(queued + k)];
      can_frame& c = b.tx[static_cast<std::size_t>(k)];
      c = can_frame{};
      c.can_id = f.id & CAN_SFF_MASK;
      c.len = std::min<std::uint8_t>(f.dlc, kMaxDataBytes);
      std::memcpy(c.data, f.data.data(), c.len);
    }
    const int r = ::sendmmsg(fd_, b.tx_msg.data(), static_cast<unsigned>(n), MSG_DONTWAIT);
    if (r <= 0) break;  // ENOBUFS / EAGAIN: the queue is full; never wait in the tick
    queued += r;
    if (r < n) break;
  }
  status_.sent += static_cast<std::uint64_t>(queued);
  status_.tx_dropped += static_cast<std::uint64_t>(total - queued);
  return queued;
}

int SocketCan::receive(std::span<CanFrame> out) noexcept {
  Buffers& b = *buffers_;
  const int room = static_cast<int>(out.size());
  int k = 0;
  while (k < room) {
    const int n = std::min(kBatch, room - k);
    for (int i = 0; i < n; ++i) {
      msghdr& h = b.rx_msg[static_cast<std::size_t>(i)].msg_hdr;
      h.msg_control = b.control[static_cast<std::size_t>(i)].bytes;
      h.msg_controllen = kControlBytes;
      h.msg_flags = 0;
    }
    const int r = ::recvmmsg(fd_, b.rx_msg.data(), static_cast<unsigned>(n), MSG_DONTWAIT, nullptr);
    if (r <= 0) break;  // EAGAIN: nothing more now
    for (int i = 0; i < r; ++i) {
      const mmsghdr& m = b.rx_msg[static_cast<std::size_t>(i)];
      const can_frame& c = b.rx[static_cast<std::size_t>(i)];
      std::int64_t stamp = 0;
      for (cmsghdr* cm = CMSG_FIRSTHDR(const_cast<msghdr*>(&m.msg_hdr)); cm != nullptr;
           cm = CMSG_NXTHDR(const_cast<msghdr*>(&m.msg_hdr), cm)) {
        if (cm->cmsg_level != SOL_SOCKET) continue;
        if (cm->cmsg_type == SCM_TIMESTAMPNS) {
          timespec ts{};
          std::memcpy(&ts, CMSG_DATA(cm), sizeof ts);
          stamp = static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
        } else if (cm->cmsg_type == SO_RXQ_OVFL) {
          std::uint32_t dropped = 0;
          std::memcpy(&dropped, CMSG_DATA(cm), sizeof dropped);
          status_.rx_dropped = dropped;  // the socket's cumulative count
        }
      }
      if (m.msg_len < sizeof(can_frame)) {
        ++status_.unsupported;
        continue;
      }
      if ((c.can_id & CAN_ERR_FLAG) != 0) {
        ++status_.error_frames;
        if ((c.can_id & CAN_ERR_BUSOFF) != 0) status_.bus_off = true;
        if ((c.can_id & CAN_ERR_RESTARTED) != 0) status_.bus_off = false;
        if ((c.can_id & CAN_ERR_LOSTARB) != 0) ++status_.lost_arbitration;
        if ((c.can_id & CAN_ERR_CRTL) != 0) {
          if ((c.data[1] & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE)) != 0)
            status_.error_passive = true;
          if ((c.data[1] & CAN_ERR_CRTL_ACTIVE) != 0) status_.error_passive = false;
        }
        continue;
      }
      if ((c.can_id & (CAN_EFF_FLAG | CAN_RTR_FLAG)) != 0 || c.len > kMaxDataBytes) {
        ++status_.unsupported;
        continue;
      }
      CanFrame& f = out[static_cast<std::size_t>(k++)];
      f.id = static_cast<std::uint16_t>(c.can_id & CAN_SFF_MASK);
      f.dlc = c.len;
      f.data.fill(0);
      std::memcpy(f.data.data(), c.data, c.len);
      f.timestamp_ns = stamp != 0 ? scaled(stamp) : 0;
    }
    if (r < n) break;
  }
  status_.received += static_cast<std::uint64_t>(k);
  return k;
}

}  // namespace icub::firmware_if
