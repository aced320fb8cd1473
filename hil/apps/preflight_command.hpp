// `icub-controller preflight [TOPOLOGY.yaml] [--root DIR] [--min-txqueuelen N] [--cpu N]
// [--allow-root]
// [--no-privileges] [--no-host]`: the control PC's pre-flight checks before `icub-controller run`
// (hil/runtime/preflight.hpp, hil/runtime/privileges.hpp), printed as a table (bus, interface,
// check, result). Exit status: 0 no error (warnings allowed), 1 an error, 2 a bad topology file
// (the message names the file, line and field).
//
// `icub-controller interfaces [TOPOLOGY.yaml]`: one `<interface> <bitrate>` line per bus, for the
// root bring-up script toolchain/can-up.sh. Exit status 0, or 2 for a bad topology file.
#pragma once

#include <functional>
#include <iosfwd>
#include <string>

#include "hil/runtime/preflight.hpp"
#include "hil/runtime/privileges.hpp"

namespace icub::hil {

struct PreflightCommandOptions {
  std::string topology_path;  // empty: the built-in default topology
  PreflightOptions checks;    // root, min_txqueuelen, controller_cpu, the bitrate query
  bool privileges = true;     // check this process's user, capabilities and limits
  bool host = true;           // check the kernel and the controller core
  PrivilegeOptions privilege_options;
  // The process's credentials (tests inject them).
  std::function<ProcessCredentials()> credentials = current_credentials;
};

[[nodiscard]] int run_preflight(const PreflightCommandOptions& options, std::ostream& out,
                                std::ostream& err);

struct InterfacesCommandOptions {
  std::string topology_path;  // empty: the built-in default topology
};

[[nodiscard]] int run_interfaces(const InterfacesCommandOptions& options, std::ostream& out,
                                 std::ostream& err);

// The table of run_preflight (also for `icub-controller run`'s start-up log).
void print_findings(const PreflightReport& report, std::ostream& out);

}  // namespace icub::hil
