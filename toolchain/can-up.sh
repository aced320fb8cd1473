#!/usr/bin/env bash
# Brings every CAN interface of a topology up at its bitrate, as root: the one privileged step of
# the deployment (icub-can-up.service runs it; docs/DEPLOYMENT.md). The interface and bitrate of
# each bus come from `icub-controller interfaces TOPOLOGY` ("<interface> <bitrate>" lines). A real CAN
# controller is set to its bitrate with restart-ms 0 (no automatic restart after bus-off: the
# controller sees the bus-off and stops safely); virtual CAN (vcan, no bit timing) is only set
# up. Every interface gets txqueuelen 1024 (SocketCAN's default 10 overflows at 1 kHz).
#
# Every interface name is checked against Linux's rules (as icub-controller checks the topology,
# firmware_if/topology.cpp) before any ip command runs: a name that breaks them refuses the lot.
#
# Usage: can-up.sh [--dry-run] [--down] [TOPOLOGY.yaml]
#   no TOPOLOGY: icub-controller's built-in default topology
#   --dry-run    print the ip commands instead of running them (no root needed)
#   --down       bring the interfaces down instead (ExecStop of icub-can-up.service)
# Environment: ICUB_CONTROLLER (default icub-controller on PATH; icub-can-up.service names the installed one),
#   ICUB_TXQUEUELEN (default 1024), ICUB_SYSFS (default /sys; tests point it at a fake tree)
set -eu

ICUB_CONTROLLER=${ICUB_CONTROLLER:-icub-controller}
TXQUEUELEN=${ICUB_TXQUEUELEN:-1024}
SYSFS=${ICUB_SYSFS:-/sys}

die() {
  echo "can-up: ERROR: $*" >&2
  exit 1
}

# What breaks Linux's interface-name rules in $1, nothing when it obeys them: 1-15 bytes
# (IFNAMSIZ - 1), no whitespace, '/', ':' or control characters, not '.' or '..', no leading '-'
# (ip would read an option). A subshell, for the C locale (bytes, ASCII classes).
ifname_problem() (
  LC_ALL=C
  name=$1
  if [ -z "${name}" ]; then
    echo "an empty name"
  elif [ "${#name}" -gt 15 ]; then
    if [[ ${name} == *[![:ascii:]]* ]]; then echo "${#name} bytes"; else echo "${#name} characters"; fi
  elif [ "${name}" = . ] || [ "${name}" = .. ]; then
    echo "'${name}'"
  elif [[ ${name} == -* ]]; then
    echo "a leading '-'"
  elif [[ ${name} == *[[:space:]]* ]]; then
    echo "whitespace"
  elif [[ ${name} == *[[:cntrl:]]* ]]; then
    echo "a control character"
  elif [[ ${name} == */* ]]; then
    echo "'/'"
  elif [[ ${name} == *:* ]]; then
    echo "':'"
  fi
)
# $1 quoted for a message, control characters escaped ($'...').
shown() (
  LC_ALL=C
  if [[ $1 == *[[:cntrl:]]* ]]; then printf '%q' "$1"; else printf "'%s'" "$1"; fi
)
IFNAME_RULE="a Linux interface name: 1-15 characters (IFNAMSIZ - 1), no whitespace, '/', ':' or control characters, not '.' or '..', not starting with '-'"

dry_run=0
down=0
topology=""
for arg in "$@"; do
  case "${arg}" in
    --dry-run) dry_run=1 ;;
    --down) down=1 ;;
    -*) die "unknown option '${arg}' (usage: $0 [--dry-run] [--down] [TOPOLOGY.yaml])" ;;
    *)
      [ -z "${topology}" ] || die "one topology file expected, found '${topology}' and '${arg}'"
      topology=${arg}
      ;;
  esac
done
source_name=${topology:-the built-in default topology}

run() {
  echo "+ $*"
  if [ "${dry_run}" -eq 1 ]; then
    return 0
  fi
  "$@" || die "'$*' failed (exit $?): see ip's message above, and ip -details link show $4"
}

command -v "${ICUB_CONTROLLER}" >/dev/null 2>&1 || die "${ICUB_CONTROLLER} not found or not executable: install it (toolchain/install-control-pc.sh) or set ICUB_CONTROLLER"
if [ "${dry_run}" -eq 0 ]; then
  [ "$(id -u)" -eq 0 ] || die "must run as root (it configures network interfaces); try --dry-run"
  command -v ip >/dev/null 2>&1 || die "'ip' not found: sudo apt install iproute2"
fi

if ! lines=$("${ICUB_CONTROLLER}" interfaces ${topology:+"${topology}"}); then
  die "'${ICUB_CONTROLLER} interfaces ${topology}' failed (the message above names the file and field)"
fi
[ -n "${lines}" ] || die "${source_name} has no buses"

# Every line checked before anything runs: "<interface> <bitrate>", the name by Linux's rules.
ifaces=()
bitrates=()
while IFS= read -r line; do
  [ -n "${line}" ] || continue
  shown_line=$(shown "${line}")
  case "${line}" in
    *' '*) ;;
    *) die "bad line from icub-controller interfaces: ${shown_line} (expected '<interface> <bitrate>')" ;;
  esac
  iface=${line% *}
  bitrate=${line##* }
  case "${bitrate}" in
    '' | *[!0-9]*) die "bad line from icub-controller interfaces: ${shown_line} (expected '<interface> <bitrate>')" ;;
  esac
  problem=$(ifname_problem "${iface}")
  [ -z "${problem}" ] ||
    die "interface $(shown "${iface}") (${source_name}): found ${problem}, expected ${IFNAME_RULE}; nothing was changed"
  ifaces+=("${iface}")
  bitrates+=("${bitrate}")
done <<<"${lines}"

count=0
for i in "${!ifaces[@]}"; do
  iface=${ifaces[i]}
  bitrate=${bitrates[i]}
  dir="${SYSFS}/class/net/${iface}"
  [ -e "${dir}" ] ||
    die "${iface} (${source_name}) does not exist: plug in the CAN adapter and load its driver (lsmod | grep can; dmesg | grep -i can), or fix the bus's interface in the topology"
  type=$(cat "${dir}/type")
  [ "${type}" = 280 ] || die "${iface} is not a CAN interface (link type ${type}, CAN is 280): fix the topology"
  if [ "${down}" -eq 1 ]; then
    run ip link set "${iface}" down
  elif [ -e "${dir}/device" ]; then
    # A CAN controller on a bus (USB, PCI, SPI): bit timing, then up.
    run ip link set "${iface}" down
    run ip link set "${iface}" type can bitrate "${bitrate}" restart-ms 0
    run ip link set "${iface}" txqueuelen "${TXQUEUELEN}"
    run ip link set "${iface}" up
  else
    echo "can-up: ${iface} is virtual CAN (no device): no bit timing"
    run ip link set "${iface}" txqueuelen "${TXQUEUELEN}"
    run ip link set "${iface}" up
  fi
  count=$((count + 1))
done

if [ "${down}" -eq 1 ]; then
  echo "can-up: ${count} interface(s) down (${source_name})"
else
  echo "can-up: ${count} interface(s) up (${source_name}); check with: icub-controller preflight ${topology}"
fi
