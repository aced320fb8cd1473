#!/usr/bin/env bash
# Brings every CAN interface of a topology up at its bitrate, as root: the one privileged step of
# the deployment (docs/DEPLOYMENT.md). Two steps, so that root parses no YAML:
#   1. unprivileged (icub-can-interfaces.service, a transient user): --write-list FILE runs
#      `icub-controller interfaces TOPOLOGY` ("<interface> <bitrate>" lines), checks every line and
#      writes them to FILE;
#   2. root with CAP_NET_ADMIN only (icub-can-up.service): --from FILE reads that list, checks
#      every line again (the file is an unprivileged user's output) and runs ip.
# A real CAN controller is set to its bitrate with restart-ms 0 (no automatic restart after
# bus-off: the controller sees the bus-off and stops safely); virtual CAN (vcan, no bit timing) is
# only set up. Every interface gets txqueuelen 1024 (SocketCAN's default 10 overflows at 1 kHz).
#
# Every line is checked before any ip command runs, and one bad line refuses the lot: the
# interface name against Linux's rules (as icub-controller checks the topology,
# firmware_if/topology.cpp), no interface twice, the bitrate a decimal number 1..1000000 without
# a leading zero (ip would read 010 as octal).
#
# Usage: can-up.sh --write-list FILE [TOPOLOGY.yaml]   step 1 (no root needed)
#        can-up.sh [--dry-run] [--down] --from FILE     step 2
#        can-up.sh --dry-run [--down] [TOPOLOGY.yaml]   the commands for a topology, printed
#   no TOPOLOGY: icub-controller's built-in default topology
#   --dry-run    print the ip commands instead of running them (no root needed)
#   --down       bring the interfaces down instead (ExecStop of icub-can-up.service)
# Environment: ICUB_CONTROLLER (default icub-controller on PATH; icub-can-interfaces.service names the installed one),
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

USAGE="usage: $0 --write-list FILE [TOPOLOGY.yaml] | [--dry-run] [--down] --from FILE | --dry-run [--down] [TOPOLOGY.yaml]"
dry_run=0
down=0
topology=""
from=""
write_list=""
while [ $# -gt 0 ]; do
  case "$1" in
    --dry-run) dry_run=1 ;;
    --down) down=1 ;;
    --from | --write-list)
      if [ $# -lt 2 ] || [ -z "$2" ]; then die "$1 needs a file (${USAGE})"; fi
      if [ "$1" = --from ]; then from=$2; else write_list=$2; fi
      shift
      ;;
    -*) die "unknown option '$1' (${USAGE})" ;;
    *)
      [ -z "${topology}" ] || die "one topology file expected, found '${topology}' and '$1'"
      topology=$1
      ;;
  esac
  shift
done
if [ -n "${write_list}" ]; then
  if [ -n "${from}" ] || [ "${dry_run}" -eq 1 ] || [ "${down}" -eq 1 ]; then
    die "--write-list takes only a topology (${USAGE})"
  fi
elif [ -n "${from}" ]; then
  [ -z "${topology}" ] || die "--from reads the list, not the topology '${topology}' (${USAGE})"
elif [ "${dry_run}" -eq 0 ]; then
  die "bringing interfaces up or down reads the list that --write-list wrote: --from FILE, never a topology (${USAGE})"
fi

run() {
  echo "+ $*"
  if [ "${dry_run}" -eq 1 ]; then
    return 0
  fi
  "$@" || die "'$*' failed (exit $?): see ip's message above, and ip -details link show $4"
}

if [ -n "${from}" ]; then
  source_name="the list ${from}"
  origin=${from}
  # Root reads this file: a regular file, not a link to one of root's, and small.
  [ -e "${from}" ] || die "${from} does not exist: start icub-can-interfaces.service (it writes the list), or write it with $0 --write-list ${from} TOPOLOGY"
  if [ -L "${from}" ] || [ ! -f "${from}" ]; then die "${from} is not a regular file (a link or a device is refused)"; fi
  size=$(wc -c <"${from}")
  [ "${size}" -le 65536 ] || die "${from} has ${size} bytes: too long for an interface list"
  # The shell would drop a NUL byte and join the name around it.
  [ "$(tr -d '\000' <"${from}" | wc -c)" -eq "${size}" ] || die "${from} holds a NUL byte: not an interface list"
  lines=$(cat "${from}")
else
  source_name=${topology:-the built-in default topology}
  origin="icub-controller interfaces"
  command -v "${ICUB_CONTROLLER}" >/dev/null 2>&1 || die "${ICUB_CONTROLLER} not found or not executable: install it (toolchain/install-control-pc.sh) or set ICUB_CONTROLLER"
  if ! lines=$("${ICUB_CONTROLLER}" interfaces ${topology:+"${topology}"}); then
    die "'${ICUB_CONTROLLER} interfaces ${topology}' failed (the message above names the file and field)"
  fi
fi
[ -n "${lines}" ] || die "${source_name} has no buses"
if [ -z "${write_list}" ] && [ "${dry_run}" -eq 0 ]; then
  [ "$(id -u)" -eq 0 ] || die "must run as root (it configures network interfaces); try --dry-run"
  command -v ip >/dev/null 2>&1 || die "'ip' not found: sudo apt install iproute2"
fi

# Every line checked before anything runs: "<interface> <bitrate>", the name by Linux's rules.
ifaces=()
bitrates=()
while IFS= read -r line; do
  [ -n "${line}" ] || continue
  shown_line=$(shown "${line}")
  case "${line}" in
    *' '*) ;;
    *) die "bad line from ${origin}: ${shown_line} (expected '<interface> <bitrate>')" ;;
  esac
  iface=${line% *}
  bitrate=${line##* }
  case "${bitrate}" in
    '' | *[!0-9]*) die "bad line from ${origin}: ${shown_line} (expected '<interface> <bitrate>')" ;;
    0*) die "bitrate ${bitrate} of $(shown "${iface}") (${source_name}): expected 1..1000000 bit/s without a leading zero; nothing was changed" ;;
  esac
  # The length first: the shell's arithmetic would wrap a longer number.
  if [ "${#bitrate}" -gt 7 ] || [ "${bitrate}" -gt 1000000 ]; then
    die "bitrate ${bitrate} of $(shown "${iface}") (${source_name}): expected 1..1000000 bit/s (classical CAN); nothing was changed"
  fi
  problem=$(ifname_problem "${iface}")
  [ -z "${problem}" ] ||
    die "interface $(shown "${iface}") (${source_name}): found ${problem}, expected ${IFNAME_RULE}; nothing was changed"
  for other in "${ifaces[@]}"; do
    [ "${other}" != "${iface}" ] || die "interface $(shown "${iface}") twice (${source_name}); nothing was changed"
  done
  ifaces+=("${iface}")
  bitrates+=("${bitrate}")
done <<<"${lines}"

if [ -n "${write_list}" ]; then
  # Written whole or not at all: a temporary file beside it, then renamed over it.
  tmp=$(mktemp "${write_list}.XXXXXX") || die "cannot write beside ${write_list} (does its directory exist?)"
  for i in "${!ifaces[@]}"; do printf '%s %s\n' "${ifaces[i]}" "${bitrates[i]}"; done >"${tmp}" ||
    { rm -f "${tmp}"; die "cannot write ${tmp}"; }
  if ! chmod 0644 "${tmp}" || ! mv -f "${tmp}" "${write_list}"; then
    rm -f "${tmp}"
    die "cannot write ${write_list}"
  fi
  echo "can-up: ${#ifaces[@]} interface(s) of ${source_name} listed in ${write_list}"
  exit 0
fi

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
  echo "can-up: ${count} interface(s) up (${source_name}); check with: icub-controller preflight TOPOLOGY"
fi
