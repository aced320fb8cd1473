#!/usr/bin/env bash
# Installs the controller on a Debian 12 control PC (docs/DEPLOYMENT.md): the system user icub,
# icub-sil, the root bring-up script, /etc/icub (topology, robot configuration and unit
# environment), /var/log/icub and the two systemd units. Prints every step. Enables only
# icub-can-up.service: the controller is started by hand, with the robot on its crane. Never run
# by the tests.
#
# Usage: sudo toolchain/install-control-pc.sh [--build-dir DIR] [--topology FILE] [--cpus LIST]
#   --build-dir DIR   where icub-sil was built (default build/release; build it with
#                     cmake --preset release && cmake --build --preset release --target icub-sil)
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
[ -x "${build_dir}/bin/icub-sil" ] ||
  die "${build_dir}/bin/icub-sil not found: cmake --preset release && cmake --build --preset release --target icub-sil"
[ -r "${topology}" ] || die "topology ${topology} not readable"
command -v systemctl >/dev/null 2>&1 || die "systemctl not found: this needs a systemd host"

# Check the topology before installing anything (names file, line and field when bad).
"${build_dir}/bin/icub-sil" interfaces "${topology}" >/dev/null ||
  die "the topology ${topology} is not valid (see above)"

if id icub >/dev/null 2>&1; then
  step "user icub exists"
else
  step "creating the system user and group icub (no login, no home)"
  useradd --system --user-group --no-create-home --home-dir /nonexistent --shell /usr/sbin/nologin icub
fi

step "installing /usr/local/bin/icub-sil"
install -m 0755 "${build_dir}/bin/icub-sil" /usr/local/bin/icub-sil
step "installing /usr/local/lib/icub/can-up.sh"
install -d -m 0755 /usr/local/lib/icub
install -m 0755 "${here}/can-up.sh" /usr/local/lib/icub/can-up.sh
step "installing /usr/local/share/doc/icub/DEPLOYMENT.md"
install -d -m 0755 /usr/local/share/doc/icub
install -m 0644 "${repo}/docs/DEPLOYMENT.md" /usr/local/share/doc/icub/DEPLOYMENT.md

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
  step "installing hil/runtime/robot.yaml (the defaults) as /etc/icub/robot.yaml"
  install -m 0644 "${repo}/hil/runtime/robot.yaml" /etc/icub/robot.yaml
fi
if [ -e /etc/icub/controller.env ]; then
  step "keeping /etc/icub/controller.env"
else
  step "writing /etc/icub/controller.env (ICUB_CPUS=${cpus})"
  cat >/etc/icub/controller.env <<ENV
# Read by icub-can-up.service and icub-controller.service (docs/DEPLOYMENT.md).
ICUB_TOPOLOGY=/etc/icub/topology.yaml
# The controller's CPU list (taskset --cpu-list): the isolated controller core and a housekeeping core.
ICUB_CPUS=${cpus}
# More icub-sil robot options: the robot configuration file (controller, startup, runner).
ICUB_ROBOT_ARGS=--config /etc/icub/robot.yaml
ENV
  chmod 0644 /etc/icub/controller.env
fi

step "creating /var/log/icub (owner icub)"
install -d -m 0750 -o icub -g icub /var/log/icub

step "installing the units in /etc/systemd/system"
install -m 0644 "${here}/systemd/icub-can-up.service" /etc/systemd/system/icub-can-up.service
install -m 0644 "${here}/systemd/icub-controller.service" /etc/systemd/system/icub-controller.service
step "systemctl daemon-reload; systemctl enable icub-can-up.service"
systemctl daemon-reload
systemctl enable icub-can-up.service

step "done. Next (docs/DEPLOYMENT.md):"
step "  sudo systemctl start icub-can-up        # the CAN interfaces up"
step "  icub-sil preflight /etc/icub/topology.yaml --cpu 3 --no-privileges   # any user"
step "  robot on the crane, then: sudo systemctl start icub-controller; journalctl -fu icub-controller"
