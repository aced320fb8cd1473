#!/usr/bin/env bash
# Installs the controller on a Debian 12 control PC (docs/DEPLOYMENT.md): the system user icub,
# then `cmake --install` of the build's runtime component into /usr/local (the programs, their
# data, the documentation, the CAN bring-up script can-up.sh and the three systemd units written
# for that prefix), /etc/icub (topology, robot configuration and unit environment) and /var/log/icub. Prints every
# step. Enables only icub-can-up.service: the controller is started by hand, with the robot on
# its crane. Never run by the tests.
#
# Usage: sudo toolchain/install-control-pc.sh [--build-dir DIR] [--topology FILE] [--cpus LIST]
#   --build-dir DIR   the build tree (default build/release; build the programs with
#                     cmake --preset release && cmake --build --preset release --target icub_programs)
#   --topology FILE   the robot's topology (default firmware_if/topologies/icub_1khz.yaml);
#                     copied to /etc/icub/topology.yaml unless one is there already
#   --cpus LIST       the controller's CPU list for ICUB_CPUS (default 2,3: the isolated
#                     controller core 3 and the housekeeping core 2); written only on first install
set -eu

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
repo=$(dirname "${here}")
build_dir="${repo}/build/release"
topology="${repo}/firmware_if/topologies/icub_1khz.yaml"
cpus="2,3"
prefix=/usr/local  # systemd reads its units in /usr/local/lib/systemd/system
units="icub-can-interfaces.service icub-can-up.service icub-controller.service"

die() {
  echo "install-control-pc: ERROR: $*" >&2
  exit 1
}
step() {
  echo "install-control-pc: $*"
}

while [ $# -gt 0 ]; do
  case "$1" in
    --build-dir) build_dir=${2:?--build-dir needs a directory}; shift 2 ;;
    --topology) topology=${2:?--topology needs a file}; shift 2 ;;
    --cpus) cpus=${2:?--cpus needs a CPU list}; shift 2 ;;
    *) die "unknown argument '$1' (usage: $0 [--build-dir DIR] [--topology FILE] [--cpus LIST])" ;;
  esac
done

[ "$(id -u)" -eq 0 ] || die "run as root: sudo $0"
[ -x "${build_dir}/bin/icub-controller" ] ||
  die "${build_dir}/bin/icub-controller not found: cmake --preset release && cmake --build --preset release --target icub_programs"
command -v cmake >/dev/null 2>&1 || die "cmake not found: toolchain/install-deps.sh"
[ -r "${topology}" ] || die "topology ${topology} not readable"
command -v systemctl >/dev/null 2>&1 || die "systemctl not found: this needs a systemd host"

# Check the topology before installing anything (names file, line and field when bad), as the
# user who called sudo (the build tree's owner): root parses no YAML, here as in the units.
as_caller=()
if [ -n "${SUDO_USER:-}" ] && [ "${SUDO_USER}" != root ] && command -v runuser >/dev/null 2>&1; then
  as_caller=(runuser -u "${SUDO_USER}" --)
fi
"${as_caller[@]}" "${build_dir}/bin/icub-controller" interfaces "${topology}" >/dev/null ||
  die "the topology ${topology} is not valid (see above)"

if id icub >/dev/null 2>&1; then
  step "user icub exists"
else
  step "creating the system user and group icub (no login, no home)"
  useradd --system --user-group --no-create-home --home-dir /nonexistent --shell /usr/sbin/nologin icub
fi

step "cmake --install ${build_dir} --prefix ${prefix} --component runtime"
cmake --install "${build_dir}" --prefix "${prefix}" --component runtime ||
  die "cmake --install failed (see above): build the programs first (--target icub_programs)"
# Earlier installs copied the units into /etc/systemd/system, where they would hide these.
for unit in ${units}; do
  if [ -e "/etc/systemd/system/${unit}" ]; then
    step "removing the earlier copy /etc/systemd/system/${unit} (now in ${prefix}/lib/systemd/system)"
    systemctl disable "${unit}" >/dev/null 2>&1 || true
    rm -f "/etc/systemd/system/${unit}"
  fi
done

install -d -m 0755 /etc/icub
if [ -e /etc/icub/topology.yaml ]; then
  step "keeping /etc/icub/topology.yaml"
else
  step "installing ${topology} as /etc/icub/topology.yaml"
  install -m 0644 "${topology}" /etc/icub/topology.yaml
fi
if [ -e /etc/icub/robot.yaml ]; then
  step "keeping /etc/icub/robot.yaml"
else
  defaults="${prefix}/share/icub_push_recovery/hil/runtime/robot.yaml"
  step "installing ${defaults} (the defaults) as /etc/icub/robot.yaml"
  install -m 0644 "${defaults}" /etc/icub/robot.yaml
fi
if [ -e /etc/icub/controller.env ]; then
  step "keeping /etc/icub/controller.env"
  grep -q -- '--config' /etc/icub/controller.env ||
    step "warning: /etc/icub/controller.env passes no --config: add --config /etc/icub/robot.yaml to ICUB_ROBOT_ARGS, or the controller runs on its built-in defaults"
else
  step "writing /etc/icub/controller.env (ICUB_CPUS=${cpus})"
  cat >/etc/icub/controller.env <<ENV
# Read by icub-can-interfaces.service and icub-controller.service (docs/DEPLOYMENT.md).
ICUB_TOPOLOGY=/etc/icub/topology.yaml
# The controller's CPU list (taskset --cpu-list): the isolated controller core and a housekeeping core.
ICUB_CPUS=${cpus}
# More icub-controller run options: the robot configuration file (controller, startup, runner).
ICUB_ROBOT_ARGS=--config /etc/icub/robot.yaml
ENV
  chmod 0644 /etc/icub/controller.env
fi

step "creating /var/log/icub (owner icub)"
install -d -m 0750 -o icub -g icub /var/log/icub

step "systemctl daemon-reload; systemctl enable icub-can-up.service (it pulls in icub-can-interfaces.service)"
systemctl daemon-reload
systemctl enable icub-can-up.service

step "done. Next (docs/DEPLOYMENT.md):"
step "  sudo systemctl start icub-can-up        # the interface list (unprivileged), then the CAN interfaces up"
step "  icub-controller preflight /etc/icub/topology.yaml --cpu 3 --no-privileges   # any user"
step "  robot on the crane, then: sudo systemctl start icub-controller; journalctl -fu icub-controller"
