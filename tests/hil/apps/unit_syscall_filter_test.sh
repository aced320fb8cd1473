#!/usr/bin/env bash
# The units' system-call allow-lists do not break what the units run. Each unit's
# SystemCallFilter= lines are expanded as systemd does (an allow-list starts with @default; a
# later "~" line removes, a later plain line adds back) with the sets of this systemd
# (`systemd-analyze syscall-filter`), and the programs run under exactly that list, every other
# call failing with EPERM (syscall_filter_exec, which counts each refusal: a refusal the program
# survives, a warning or a fallback, fails the test as well):
#   icub-controller.service: the controller's activation in the shared-memory SIL
#     (`icub-sil sil --mode paced`, 2 s simulated; the controller child is taskset + icub-controller
#     as in the unit's ExecStart), under the unit's limits where they can be set: configuration,
#     privilege checks, mlockall, SCHED_FIFO, the buses, the loop and the safe stop;
#   icub-can-interfaces.service: can-up.sh --write-list with icub-controller interfaces;
#   icub-can-up.service: can-up.sh --dry-run --from the list (a fake sysfs) and, as root,
#     ip -details link show.
# The argument filters of the other settings (RestrictAddressFamilies=, MemoryDenyWriteExecute=,
# ...) are not reproduced. Exit 77 (skipped) without systemd-analyze.
# Usage: unit_syscall_filter_test.sh UNITS_DIR SYSCALL_FILTER_EXEC ICUB_SIL ICUB_CONTROLLER CAN_UP
set -uo pipefail
units=$1
launcher=$2
sil=$3
controller=$4
can_up=$5
command -v systemd-analyze >/dev/null 2>&1 || {
  echo "SKIP: no systemd-analyze"
  exit 77
}
work=$(mktemp -d)
trap 'rm -rf "${work}"' EXIT
fail=0

# Every set once: "@set name" lines.
systemd-analyze syscall-filter --no-pager 2>/dev/null |
  awk '/^@/ { set = $1; next } /^ +[^ #]/ && set != "" { print set, $1 }' >"${work}/sets"
declare -A members=()
while read -r set name; do members[${set}]+="${name} "; done <"${work}/sets"
[ -n "${members[@system-service]:-}" ] || {
  echo "FAIL: systemd-analyze syscall-filter lists no @system-service"
  exit 1
}

# The calls of a token (a set, recursively, or a name), one a line.
expand() {
  local t
  if [[ $1 == @* ]]; then
    [ -n "${members[$1]:-}" ] || {
      echo "FAIL: unknown set $1" >&2
      return 1
    }
    for t in ${members[$1]}; do expand "${t}" || return 1; done
  else
    echo "$1"
  fi
}

# The allow-list of unit $1 into file $2, sorted, as systemd builds it.
allow_list() {
  local unit=$1 out=$2 value tokens first=1 t
  declare -A allowed=()
  grep -q '^SystemCallErrorNumber=EPERM$' "${unit}" || {
    echo "FAIL: ${unit##*/}: no SystemCallErrorNumber=EPERM: a refused call would kill it"
    return 1
  }
  while IFS= read -r value; do
    value=${value#SystemCallFilter=}
    if [ -z "${value}" ]; then # an empty assignment resets the list
      allowed=()
      first=1
      continue
    fi
    if [[ ${value} == '~'* ]]; then
      ((first == 0)) || {
        echo "FAIL: ${unit##*/}: the filter starts with a deny-list, not an allow-list"
        return 1
      }
      tokens=${value#\~}
      for t in $(for w in ${tokens}; do expand "${w}"; done); do unset "allowed[${t}]"; done
    else
      if ((first == 1)); then
        for t in $(expand @default); do allowed[${t}]=1; done
      fi
      for t in $(for w in ${value}; do expand "${w}"; done); do allowed[${t}]=1; done
    fi
    first=0
  done < <(grep '^SystemCallFilter=' "${unit}")
  ((first == 0)) || {
    echo "FAIL: ${unit##*/}: no SystemCallFilter="
    return 1
  }
  printf '%s\n' "${!allowed[@]}" | sort >"${out}"
}

# Runs "$@" under the allow-list $1 (label $2), the launcher itself under "${outside[@]}";
# checks its exit status 0 and no refused call.
outside=()
filtered() {
  local list=$1 label=$2
  shift 2
  : >"${work}/report"
  "${outside[@]}" "${launcher}" --allow "${list}" --report "${work}/report" -- "$@" >"${work}/out" 2>&1
  local rc=$?
  if ((rc != 0)) || [ "$(cat "${work}/report")" != "no call refused" ]; then
    echo "FAIL: ${label}: exit ${rc}; $(cat "${work}/report")"
    tail -20 "${work}/out"
    fail=1
  else
    echo "${label}: exit 0, no call refused"
  fi
}

for unit in icub-controller icub-can-interfaces icub-can-up; do
  allow_list "${units}/${unit}.service" "${work}/${unit}.allow" || exit 1
  for must in sched_setscheduler sched_setaffinity mlockall; do
    if [ "${unit}" = icub-controller ] && ! grep -qx "${must}" "${work}/${unit}.allow"; then
      echo "FAIL: ${unit}.service does not allow ${must}"
      fail=1
    fi
  done
  echo "${unit}.service: $(wc -l <"${work}/${unit}.allow") calls allowed"
done

# The controller in the SIL, started as the unit starts it: taskset on the CPUs it may use.
cpus=$(sed -n 's/^Cpus_allowed_list:[[:space:]]*//p' /proc/self/status)
cat >"${work}/controller" <<EOF
#!/bin/sh
exec "${launcher}" --allow "${work}/icub-controller.allow" --report "${work}/controller.report" \
  --like-unit -- taskset --cpu-list "${cpus}" "${controller}" "\$@"
EOF
chmod +x "${work}/controller"
: >"${work}/controller.report"
out=$(ICUB_CONTROLLER="${work}/controller" TMPDIR="${work}" "${sil}" sil --mode paced \
  --max-duration 2 --quiet 2>&1)
summary=$(grep '^icub-sil sil: plant exit' <<<"${out}")
if [[ ${summary} != *"controller exit 0,"* ]] || [ "$(cat "${work}/controller.report")" != "no call refused" ]; then
  echo "FAIL: the controller under icub-controller.service's list: ${summary:-no summary}; $(cat "${work}/controller.report")"
  grep -v '^  ' <<<"${out}" | tail -30
  fail=1
else
  echo "icub-controller (SIL, paced, 2 s): ${summary#icub-sil sil: }; no call refused"
  grep '^syscall_filter_exec: ' <<<"${out}" | grep -v 'no call refused'
fi

# The list step, then root's step on a fake sysfs holding the listed interfaces.
list="${work}/interfaces"
ICUB_CONTROLLER="${controller}" filtered "${work}/icub-can-interfaces.allow" \
  "can-up.sh --write-list (icub-can-interfaces.service's list)" bash "${can_up}" --write-list "${list}"
while read -r iface _; do
  mkdir -p "${work}/sys/class/net/${iface}"
  echo 280 >"${work}/sys/class/net/${iface}/type"
done <"${list}"
ICUB_SYSFS="${work}/sys" filtered "${work}/icub-can-up.allow" \
  "can-up.sh --dry-run --from (icub-can-up.service's list)" bash "${can_up}" --dry-run --from "${list}"
# As root only, as in the unit: run by another user, ip drops its capabilities first (capset, which
# the list refuses as the unit's user root never needs it).
if command -v ip >/dev/null 2>&1 && [ "$(id -u)" -eq 0 ]; then
  filtered "${work}/icub-can-up.allow" "ip -details link show (icub-can-up.service's list)" \
    ip -details link show
fi
# And ip changing an interface, where a private network namespace can be had (root): its loopback.
if command -v ip >/dev/null 2>&1 && [ "$(id -u)" -eq 0 ] && unshare -n true 2>/dev/null; then
  outside=(unshare -n)
  filtered "${work}/icub-can-up.allow" "ip link set lo txqueuelen 1024 up (icub-can-up.service's list, a private network)" \
    ip link set lo txqueuelen 1024 up
  outside=()
fi
exit "${fail}"
