#include "hil/runtime/preflight.hpp"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace icub::hil {

const char* severity_name(Severity s) noexcept {
  switch (s) {
    case Severity::kOk:
      return "ok";
    case Severity::kInfo:
      return "info";
    case Severity::kWarning:
      return "WARNING";
    case Severity::kError:
      return "ERROR";
  }
  return "?";
}

int PreflightReport::count(Severity s) const noexcept {
  return static_cast<int>(std::count_if(findings.begin(), findings.end(),
                                        [s](const Finding& f) { return f.severity == s; }));
}

void PreflightReport::append(const PreflightReport& other) {
  findings.insert(findings.end(), other.findings.begin(), other.findings.end());
}

std::vector<int> parse_cpu_list(const std::string& text) {
  std::vector<int> cpus;
  std::stringstream in(text);
  std::string part;
  while (std::getline(in, part, ',')) {
    part.erase(
        std::remove_if(part.begin(), part.end(), [](char c) { return c == ' ' || c == '\n'; }),
        part.end());
    if (part.empty()) continue;
    const std::size_t dash = part.find('-');
    char* end = nullptr;
    const long first = std::strtol(part.c_str(), &end, 10);
    if (end == part.c_str()) continue;
    long last = first;
    if (dash != std::string::npos) {
      const char* second = part.c_str() + dash + 1;
      last = std::strtol(second, &end, 10);
      if (end == second) continue;
    } else if (*end != '\0') {
      continue;
    }
    for (long c = first; c <= last && c - first < 4096; ++c) cpus.push_back(static_cast<int>(c));
  }
  return cpus;
}

namespace {

namespace fs = std::filesystem;

// The first line of a sysfs/procfs file, or false when it cannot be read.
[[nodiscard]] bool read_line(const fs::path& path, std::string& line) {
  std::ifstream f(path);
  if (!f) return false;
  std::getline(f, line);
  return true;
}

[[nodiscard]] bool read_long(const fs::path& path, long& value) {
  std::string line;
  if (!read_line(path, line)) return false;
  char* end = nullptr;
  const int base = line.rfind("0x", 0) == 0 ? 16 : 10;
  value = std::strtol(line.c_str(), &end, base);
  return end != line.c_str();
}

constexpr long kArphrdCan = 280;  // ARPHRD_CAN of <linux/if_arp.h>
constexpr long kIffUp = 0x1;      // IFF_UP of <net/if.h>

std::string bitrate_text(double bps) { return std::to_string(static_cast<long long>(bps)); }

class BusChecks {
 public:
  BusChecks(const firmware_if::BusConfig& bus, const PreflightOptions& o, PreflightReport& r)
      : bus_(bus), o_(o), r_(r), dir_(fs::path(o.root) / "sys/class/net" / bus.interface) {}

  void run() {
    if (!exists() || !is_can()) return;
    up();
    txqueuelen();
    bitrate();
  }

 private:
  void add(Severity s, const std::string& check, const std::string& message) {
    r_.findings.push_back({s, bus_.name, bus_.interface, check, message});
  }
  // "can3 (bus left_hip)"
  std::string who() const { return bus_.interface + " (bus " + bus_.name + ")"; }
  std::string bring_up() const {
    return "sudo ip link set " + bus_.interface + " up type can bitrate " +
           bitrate_text(bus_.bitrate_bps) + ", or start icub-can-up.service";
  }

  bool exists() {
    std::error_code ec;
    if (fs::exists(dir_, ec)) {
      add(Severity::kOk, "exists", dir_.string());
      return true;
    }
    add(Severity::kError, "exists",
        who() + " does not exist (no " + dir_.string() +
            "): plug in the CAN adapter and load its driver (lsmod | grep can; dmesg | grep -i "
            "can), or fix the bus's `interface:` in the topology file");
    return false;
  }

  bool is_can() {
    long type = 0;
    if (!read_long(dir_ / "type", type)) {
      add(Severity::kError, "type", who() + ": cannot read " + (dir_ / "type").string());
      return false;
    }
    if (type != kArphrdCan) {
      add(Severity::kError, "type",
          who() + " is not a CAN interface (link type " + std::to_string(type) +
              ", CAN is 280): fix the bus's `interface:` in the topology file");
      return false;
    }
    add(Severity::kOk, "type", "CAN (link type 280)");
    return true;
  }

  void up() {
    long flags = 0;
    std::string operstate;
    const bool have_flags = read_long(dir_ / "flags", flags);
    (void)read_line(dir_ / "operstate", operstate);  // unreadable: empty, reported as "?"
    const bool admin_up = have_flags ? (flags & kIffUp) != 0 : operstate == "up";
    if (!admin_up) {
      add(Severity::kError, "up", who() + " is down: " + bring_up());
    } else if (operstate == "down" || operstate == "lowerlayerdown" || operstate == "dormant") {
      // Up but no carrier: a CAN controller drops its carrier at bus-off.
      add(Severity::kError, "up",
          who() + " is up but its link is " + operstate +
              " (bus-off?): check the cable, the 120 ohm termination and the boards' power, then "
              "sudo ip link set " +
              bus_.interface + " down && sudo ip link set " + bus_.interface +
              " up, or restart icub-can-up.service");
    } else {
      add(Severity::kOk, "up", "up (operstate " + (operstate.empty() ? "?" : operstate) + ")");
    }
  }

  void txqueuelen() {
    long qlen = 0;
    if (!read_long(dir_ / "tx_queue_len", qlen)) {
      add(Severity::kWarning, "txqueuelen",
          who() + ": cannot read " + (dir_ / "tx_queue_len").string());
      return;
    }
    if (qlen < o_.min_txqueuelen) {
      add(Severity::kWarning, "txqueuelen",
          who() + " txqueuelen " + std::to_string(qlen) + " < " +
              std::to_string(o_.min_txqueuelen) +
              ": a 1 kHz cycle's frames can overflow it (ENOBUFS, dropped setpoints): sudo ip link "
              "set " +
              bus_.interface + " txqueuelen 1024, or start icub-can-up.service");
      return;
    }
    add(Severity::kOk, "txqueuelen", std::to_string(qlen));
  }

  void bitrate() {
    if (!o_.query_link) {
      add(Severity::kInfo, "bitrate", "not checked (no link query)");
      return;
    }
    const firmware_if::CanLinkInfo link = o_.query_link(bus_.interface);
    if (!link.error.empty()) {
      add(Severity::kWarning, "bitrate",
          who() + ": cannot read the bit timing over netlink (" + link.error +
              "): check it with ip -details link show " + bus_.interface);
      return;
    }
    if (link.is_virtual()) {
      add(Severity::kInfo, "bitrate", "virtual CAN (" + link.kind + "): bitrate not applicable");
      return;
    }
    if (!link.has_bittiming || link.bitrate_bps == 0) {
      add(Severity::kError, "bitrate",
          who() + " has no bitrate set" +
              (link.kind.empty() ? std::string() : " (link kind " + link.kind + ")") + ": " +
              bring_up());
      return;
    }
    if (static_cast<double>(link.bitrate_bps) != bus_.bitrate_bps) {
      add(Severity::kError, "bitrate",
          who() + " runs at " + std::to_string(link.bitrate_bps) + " bit/s, the topology says " +
              bitrate_text(bus_.bitrate_bps) + ": sudo ip link set " + bus_.interface + " down; " +
              bring_up());
    } else {
      add(Severity::kOk, "bitrate", std::to_string(link.bitrate_bps) + " bit/s");
    }
    if (link.listen_only) {
      add(Severity::kError, "ctrlmode",
          who() + " is in listen-only mode: the host cannot send setpoints: sudo ip link set " +
              bus_.interface + " down; sudo ip link set " + bus_.interface +
              " up type can listen-only off, or restart icub-can-up.service");
    }
    using firmware_if::CanLinkState;
    if (link.state == CanLinkState::kBusOff) {
      add(Severity::kError, "can-state",
          who() +
              " is BUS-OFF: check the cable, termination and bitrate, then restart it (sudo ip "
              "link set " +
              bus_.interface + " down && sudo ip link set " + bus_.interface + " up)");
    } else if (link.state == CanLinkState::kErrorPassive ||
               link.state == CanLinkState::kErrorWarning) {
      add(Severity::kWarning, "can-state",
          who() + " is " + firmware_if::can_link_state_name(link.state) +
              ": frames are failing on the bus (cable, termination, a board at another bitrate); "
              "see ip -details -statistics link show " +
              bus_.interface);
    } else if (link.state != CanLinkState::kUnknown) {
      add(Severity::kOk, "can-state", firmware_if::can_link_state_name(link.state));
    }
  }

  const firmware_if::BusConfig& bus_;
  const PreflightOptions& o_;
  PreflightReport& r_;
  fs::path dir_;
};

}  // namespace

PreflightReport check_interfaces(const firmware_if::Topology& topology,
                                 const PreflightOptions& options) {
  PreflightReport report;
  for (const firmware_if::BusConfig& bus : topology.buses) {
    if (bus.transport == firmware_if::BusTransport::kSharedMemory) {
      report.findings.push_back({Severity::kInfo, bus.name, bus.interface, "transport",
                                 "the user-space virtual bus in shared memory: no CAN checks"});
      continue;
    }
    BusChecks(bus, options, report).run();
  }
  return report;
}

PreflightReport check_host(const PreflightOptions& o) {
  PreflightReport r;
  const fs::path sys = fs::path(o.root) / "sys";
  auto add = [&r](Severity s, const std::string& check, const std::string& message) {
    r.findings.push_back({s, "", "", check, message});
  };

  std::string line;
  if (read_line(sys / "kernel/realtime", line) && line == "1") {
    add(Severity::kOk, "rt-kernel", "PREEMPT_RT");
  } else {
    add(Severity::kWarning, "rt-kernel",
        "not a PREEMPT_RT kernel (no /sys/kernel/realtime): sudo apt install linux-image-rt-amd64 "
        "and reboot into it (docs/DEPLOYMENT.md)");
  }

  if (o.controller_cpu < 0) {
    add(Severity::kInfo, "cpu", "no controller core given: isolation and governor not checked");
    return r;
  }
  const std::string cpu = std::to_string(o.controller_cpu);
  const fs::path cpu_dir = sys / "devices/system/cpu" / ("cpu" + cpu);
  std::error_code ec;
  if (!fs::exists(cpu_dir, ec)) {
    add(Severity::kWarning, "cpu", "core " + cpu + " does not exist (no " + cpu_dir.string() + ")");
    return r;
  }
  const auto listed = [&](const char* file) {
    std::string text;
    if (!read_line(sys / "devices/system/cpu" / file, text)) return false;
    const std::vector<int> cpus = parse_cpu_list(text);
    return std::find(cpus.begin(), cpus.end(), o.controller_cpu) != cpus.end();
  };
  if (listed("isolated")) {
    add(Severity::kOk, "isolcpus", "core " + cpu + " isolated");
  } else {
    add(Severity::kWarning, "isolcpus",
        "core " + cpu + " is not isolated: add isolcpus=" + cpu + " nohz_full=" + cpu +
            " rcu_nocbs=" + cpu + " to GRUB_CMDLINE_LINUX, sudo update-grub, reboot");
  }
  if (listed("nohz_full")) {
    add(Severity::kOk, "nohz_full", "core " + cpu + " tickless");
  } else {
    add(Severity::kWarning, "nohz_full",
        "core " + cpu + " is not in nohz_full: add nohz_full=" + cpu +
            " to the kernel command line");
  }
  if (read_line(cpu_dir / "cpufreq/scaling_governor", line)) {
    if (line == "performance") {
      add(Severity::kOk, "governor", "performance");
    } else {
      add(Severity::kWarning, "governor",
          "core " + cpu + " governor is " + line + ": echo performance | sudo tee " +
              "/sys/devices/system/cpu/cpu" + cpu +
              "/cpufreq/scaling_governor (docs/DEPLOYMENT.md)");
    }
  } else {
    add(Severity::kInfo, "governor", "no cpufreq for core " + cpu + " (fixed frequency)");
  }
  if (read_line(sys / "devices/system/cpu/smt/active", line)) {
    if (line == "1") {
      add(Severity::kWarning, "smt",
          "SMT is on: the controller core's sibling thread shares its pipeline and caches: nosmt "
          "on the kernel command line, or disable SMT in the firmware set-up");
    } else {
      add(Severity::kOk, "smt", "off");
    }
  }
  return r;
}

}  // namespace icub::hil
