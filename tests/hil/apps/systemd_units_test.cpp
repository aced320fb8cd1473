// The deployment files (toolchain/systemd/*.service.in as written for the prefix /usr/local,
// toolchain/can-up.sh, toolchain/install-control-pc.sh): the units' key lines, `systemd-analyze
// verify` when it exists, `bash -n` (and shellcheck when it exists) on the scripts, and can-up.sh
// --dry-run on a fake sysfs tree with a stand-in icub-controller.
#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <sys/wait.h>

#include "tests/hil/runtime/fake_sysfs.hpp"

namespace {

namespace fs = std::filesystem;
const fs::path kToolchain = fs::path(ICUB_SOURCE_DIR) / "toolchain";
const fs::path kUnits = ICUB_UNITS_DIR;

std::string read(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

struct Shell {
  int code;
  std::string output;  // stdout and stderr
};

Shell sh(const std::string& command) {
  Shell r{-1, ""};
  FILE* p = ::popen((command + " 2>&1").c_str(), "r");
  if (p == nullptr) return r;
  std::array<char, 4096> buf{};
  std::size_t n = 0;
  while ((n = std::fread(buf.data(), 1, buf.size(), p)) > 0) r.output.append(buf.data(), n);
  const int status = ::pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

bool has_line(const std::string& text, const std::string& line) {
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) {
    if (l == line) return true;
  }
  return false;
}

TEST(SystemdUnits, ControllerKeyLines) {
  const std::string unit = read(kUnits / "icub-controller.service");
  for (const char* line : {
           "Requires=icub-can-up.service",
           "After=icub-can-up.service",
           "User=icub",
           "Group=icub",
           // No capability: SCHED_FIFO and mlockall through the limits.
           "AmbientCapabilities=",
           "CapabilityBoundingSet=",
           "NoNewPrivileges=yes",
           "LimitRTPRIO=99",
           "LimitMEMLOCK=infinity",
           "EnvironmentFile=/etc/icub/controller.env",
           "ExecStart=/usr/bin/taskset --cpu-list ${ICUB_CPUS} /usr/local/bin/icub-controller run "
           "--topology ${ICUB_TOPOLOGY} $ICUB_ROBOT_ARGS",
           "ProtectSystem=strict",
           "ReadWritePaths=/var/log/icub",
           "KillSignal=SIGTERM",
           "TimeoutStopSec=30",
           "Restart=no",
           "PrivateDevices=yes",
           "RestrictAddressFamilies=AF_CAN AF_NETLINK AF_UNIX",
           "SystemCallFilter=@system-service",
           "SystemCallFilter=~@privileged",
           "SystemCallFilter=sched_setscheduler sched_setparam sched_setattr sched_setaffinity "
           "mlockall",
           "SystemCallErrorNumber=EPERM",
       }) {
    EXPECT_TRUE(has_line(unit, line)) << line;
  }
  // Never started at boot, never regains root; SCHED_FIFO and the CAN buses stay reachable.
  EXPECT_EQ(unit.find("WantedBy="), std::string::npos);
  EXPECT_EQ(unit.find("RestrictRealtime=yes"), std::string::npos);
  EXPECT_EQ(unit.find("PrivateNetwork=yes"), std::string::npos);
  EXPECT_EQ(unit.find("User=root"), std::string::npos);
}

TEST(SystemdUnits, CanInterfacesKeyLines) {
  const std::string unit = read(kUnits / "icub-can-interfaces.service");
  for (const char* line : {
           "Type=oneshot",
           "RemainAfterExit=yes",
           "DynamicUser=yes",
           "Before=icub-can-up.service",
           "PartOf=icub-can-up.service",
           "RuntimeDirectory=icub-can",
           "EnvironmentFile=/etc/icub/controller.env",
           "Environment=ICUB_CONTROLLER=/usr/local/bin/icub-controller",
           "ExecStart=/usr/local/libexec/icub_push_recovery/can-up.sh --write-list "
           "/run/icub-can/interfaces ${ICUB_TOPOLOGY}",
           "CapabilityBoundingSet=",
           "PrivateNetwork=yes",
           "SystemCallErrorNumber=EPERM",
       }) {
    EXPECT_TRUE(has_line(unit, line)) << line;
  }
  EXPECT_EQ(unit.find("User=root"), std::string::npos);
}

TEST(SystemdUnits, CanUpKeyLines) {
  const std::string unit = read(kUnits / "icub-can-up.service");
  for (const char* line : {
           "Type=oneshot",
           "RemainAfterExit=yes",
           "User=root",
           "Before=icub-controller.service",
           "Requires=icub-can-interfaces.service",
           "ExecStart=/usr/local/libexec/icub_push_recovery/can-up.sh --from "
           "/run/icub-can/interfaces",
           "ExecStop=/usr/local/libexec/icub_push_recovery/can-up.sh --down --from "
           "/run/icub-can/interfaces",
           "CapabilityBoundingSet=CAP_NET_ADMIN",
           "SystemCallErrorNumber=EPERM",
           "WantedBy=multi-user.target",
       }) {
    EXPECT_TRUE(has_line(unit, line)) << line;
  }
  // Root reads the list only: neither the topology nor the program that parses it.
  EXPECT_EQ(unit.find("ICUB_TOPOLOGY"), std::string::npos);
  EXPECT_EQ(unit.find("icub-controller interfaces"), std::string::npos);
  EXPECT_EQ(unit.find("EnvironmentFile="), std::string::npos);
  EXPECT_TRUE(has_line(unit,
                       "After=icub-can-interfaces.service systemd-udevd.service "
                       "network-pre.target"));
}

// Every path of the units comes from the install prefix: none is written in the templates.
TEST(SystemdUnits, PathsFromThePrefix) {
  for (const char* name :
       {"icub-can-interfaces.service", "icub-can-up.service", "icub-controller.service"}) {
    const std::string in = read(kToolchain / "systemd" / (std::string(name) + ".in"));
    ASSERT_FALSE(in.empty()) << name;
    EXPECT_EQ(in.find("/usr/local"), std::string::npos) << name;
    EXPECT_TRUE(has_line(read(kUnits / name),
                         "Documentation=file:/usr/local/share/doc/icub_push_recovery/docs/"
                         "DEPLOYMENT.md"))
        << name;
  }
}

// systemd-analyze verify on copies whose executables exist (verify checks ExecStart paths).
TEST(SystemdUnits, SystemdAnalyzeVerify) {
  if (sh("command -v systemd-analyze").code != 0) GTEST_SKIP() << "no systemd-analyze";
  const fs::path dir = fs::path(::testing::TempDir()) / "icub_units_verify";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path fake = dir / "fake-exe";
  std::ofstream(fake) << "#!/bin/sh\nexit 0\n";
  fs::permissions(fake, fs::perms::owner_all);
  for (const char* name :
       {"icub-can-interfaces.service", "icub-can-up.service", "icub-controller.service"}) {
    std::string text = read(kUnits / name);
    for (const std::string exe :
         {"/usr/local/bin/icub-controller", "/usr/local/libexec/icub_push_recovery/can-up.sh"}) {
      for (std::size_t at; (at = text.find(exe)) != std::string::npos;) {
        text.replace(at, exe.size(), fake.string());
      }
    }
    std::ofstream(dir / name) << text;
  }
  const Shell r = sh("cd '" + dir.string() +
                     "' && systemd-analyze verify --man=no icub-can-interfaces.service "
                     "icub-can-up.service icub-controller.service");
  EXPECT_EQ(r.code, 0) << r.output;
  // verify exits 0 on unknown keys and bad values too; it must print nothing about our units.
  EXPECT_EQ(r.output.find("icub-"), std::string::npos) << r.output;
  fs::remove_all(dir);
}

TEST(Scripts, BashSyntax) {
  for (const char* script : {"can-up.sh", "install-control-pc.sh"}) {
    const Shell r = sh("bash -n '" + (kToolchain / script).string() + "'");
    EXPECT_EQ(r.code, 0) << script << ": " << r.output;
  }
}

TEST(Scripts, Shellcheck) {
  if (sh("command -v shellcheck").code != 0) GTEST_SKIP() << "no shellcheck";
  for (const char* script : {"can-up.sh", "install-control-pc.sh"}) {
    const Shell r = sh("shellcheck '" + (kToolchain / script).string() + "'");
    EXPECT_EQ(r.code, 0) << script << ": " << r.output;
  }
}

class CanUpDryRun : public ::testing::Test {
 protected:
  CanUpDryRun() : sysfs_("can_up") {
    sil_ = fs::path(sysfs_.root()) / "icub-controller";
    std::ofstream(sil_) << "#!/bin/sh\n[ \"$1\" = interfaces ] || exit 3\n"
                           "[ -z \"$2\" ] || { echo \"$2:3:5: bitrate_bps: bad\" >&2; exit 2; }\n"
                           "echo 'can0 1000000'\necho 'vcan0 500000'\n";
    fs::permissions(sil_, fs::perms::owner_all);
  }
  Shell run(const std::string& args) {
    return sh("ICUB_CONTROLLER='" + sil_.string() + "' ICUB_SYSFS='" + sysfs_.root() +
              "/sys' bash '" + (kToolchain / "can-up.sh").string() + "' --dry-run " + args);
  }
  icub::hil::testing::FakeSysfs sysfs_;
  fs::path sil_;
};

TEST_F(CanUpDryRun, RealAndVirtualInterfaces) {
  sysfs_.add_interface("can0", 280, 0x80, "down", 10, true);
  sysfs_.add_vcan("vcan0", 10);
  const Shell r = run("");
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("+ ip link set can0 down\n"
                          "+ ip link set can0 type can bitrate 1000000 restart-ms 0\n"
                          "+ ip link set can0 txqueuelen 1024\n"
                          "+ ip link set can0 up\n"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("vcan0 is virtual CAN (no device): no bit timing\n"
                          "+ ip link set vcan0 txqueuelen 1024\n"
                          "+ ip link set vcan0 up\n"),
            std::string::npos)
      << r.output;
  EXPECT_EQ(r.output.find("vcan0 type can"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("can-up: 2 interface(s) up"), std::string::npos) << r.output;

  const Shell down = run("--down");
  EXPECT_EQ(down.code, 0) << down.output;
  EXPECT_NE(down.output.find("+ ip link set can0 down\n+ ip link set vcan0 down\n"),
            std::string::npos)
      << down.output;
}

// The two steps of the units: the list written from the topology, then the commands from the list
// alone (the stand-in is gone by then: root runs no icub-controller).
TEST_F(CanUpDryRun, TheListRootReads) {
  sysfs_.add_interface("can0", 280, 0x80, "down", 10, true);
  sysfs_.add_vcan("vcan0", 10);
  const std::string list = sysfs_.root() + "/interfaces";
  const Shell write = sh("ICUB_CONTROLLER='" + sil_.string() + "' bash '" +
                         (kToolchain / "can-up.sh").string() + "' --write-list '" + list + "'");
  ASSERT_EQ(write.code, 0) << write.output;
  EXPECT_EQ(read(list), "can0 1000000\nvcan0 500000\n");
  fs::remove(sil_);
  const Shell r = run("--from '" + list + "'");
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("+ ip link set can0 type can bitrate 1000000 restart-ms 0\n"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("can-up: 2 interface(s) up (the list " + list + ")"), std::string::npos)
      << r.output;
}

TEST_F(CanUpDryRun, ClearErrors) {
  sysfs_.add_interface("can0", 280, 0x80, "down", 10, true);  // no vcan0
  Shell r = run("");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("can-up: ERROR: vcan0 (the built-in default topology) does not exist: "
                          "plug in the CAN adapter"),
            std::string::npos)
      << r.output;

  sysfs_.add_interface("vcan0", 1, 0x1003, "up", 1000);
  r = run("");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("vcan0 is not a CAN interface (link type 1"), std::string::npos)
      << r.output;

  r = run("robot.yaml");  // the stand-in rejects any file, as icub-controller does a bad one
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("robot.yaml:3:5: bitrate_bps: bad"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("interfaces robot.yaml' failed"), std::string::npos) << r.output;

  r = run("--bogus");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("unknown option '--bogus'"), std::string::npos) << r.output;
}

}  // namespace
