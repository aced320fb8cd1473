#!/usr/bin/env bash
# toolchain/can-up.sh re-checks every "<interface> <bitrate>" line by Linux's interface-name rules
# (no name twice, the bitrate 1..1000000 without a leading zero) and refuses a bad one (exit 1,
# the name, what breaks the rule, the rule) before any ip command, even after good lines; for
# each place the lines come from: `icub-controller interfaces` (--dry-run TOPOLOGY, --write-list)
# and the list file that root reads (--from). Runs against a stand-in icub-controller and a fake
# sysfs, with --dry-run: no root, no interface touched.
# Usage: can_up_names_test.sh CAN_UP_SCRIPT
set -uo pipefail
script="$1"
work=$(mktemp -d)
trap 'rm -rf "${work}"' EXIT
fail=0

# The stand-in prints FAKE_LINES ('\n', '\xNN' escapes expanded); the fake sysfs has vcan0.
cat >"${work}/icub-controller" <<'EOF'
#!/usr/bin/env bash
[ "$1" = interfaces ] || exit 3
printf '%b\n' "${FAKE_LINES}"
EOF
chmod +x "${work}/icub-controller"
mkdir -p "${work}/sys/class/net/vcan0"
echo 280 >"${work}/sys/class/net/vcan0/type"

rule="expected a Linux interface name: 1-15 characters (IFNAMSIZ - 1), no whitespace, '/', ':' or control characters, not '.' or '..', not starting with '-'"

# can-up.sh with the lines $2 ('\n', '\xNN' escapes expanded) in mode $1: "controller" (--dry-run,
# the stand-in prints them), "list" (--dry-run --from a file holding them) or "write" (--write-list
# with the stand-in); output in ${out}, status in ${rc}; ${src} and ${origin} as the messages name
# the lines' source.
list="${work}/interfaces"
run() {
  local mode=$1
  case "${mode}" in
    controller)
      src="the built-in default topology" origin="icub-controller interfaces"
      out=$(FAKE_LINES="$2" ICUB_CONTROLLER="${work}/icub-controller" ICUB_SYSFS="${work}/sys" \
        bash "${script}" --dry-run 2>&1)
      ;;
    list)
      src="the list ${list}" origin="${list}"
      printf '%b\n' "$2" >"${list}"
      out=$(ICUB_CONTROLLER=/nonexistent ICUB_SYSFS="${work}/sys" \
        bash "${script}" --dry-run --from "${list}" 2>&1)
      ;;
    write)
      src="the built-in default topology" origin="icub-controller interfaces"
      rm -f "${list}"
      out=$(FAKE_LINES="$2" ICUB_CONTROLLER="${work}/icub-controller" ICUB_SYSFS="${work}/sys" \
        bash "${script}" --write-list "${list}" 2>&1)
      ;;
  esac
  rc=$?
}

# Refused: "<lines>|<what the message must hold>" (@SRC@, @ORIGIN@: the source as named). Each bad
# line follows a good one, so a check made while bringing interfaces up would already have printed
# an ip command.
cases=(
  "vcan0 1000000\n 1000000|interface '' (@SRC@): found an empty name, ${rule}"
  "vcan0 1000000\ncan0123456789abc 1000000|interface 'can0123456789abc' (@SRC@): found 16 characters, ${rule}"
  "vcan0 1000000\ncan 0 1000000|interface 'can 0' (@SRC@): found whitespace, ${rule}"
  "vcan0 1000000\ncan\t0 1000000|interface \$'can\\t0' (@SRC@): found whitespace, ${rule}"
  "vcan0 1000000\ncan/0 1000000|interface 'can/0' (@SRC@): found '/', ${rule}"
  "vcan0 1000000\n../../x 1000000|interface '../../x' (@SRC@): found '/', ${rule}"
  "vcan0 1000000\ncan:0 1000000|interface 'can:0' (@SRC@): found ':', ${rule}"
  "vcan0 1000000\n. 1000000|interface '.' (@SRC@): found '.', ${rule}"
  "vcan0 1000000\n.. 1000000|interface '..' (@SRC@): found '..', ${rule}"
  "vcan0 1000000\n-can0 1000000|interface '-can0' (@SRC@): found a leading '-', ${rule}"
  "vcan0 1000000\ncan\x01 1000000|interface \$'can\\001' (@SRC@): found a control character, ${rule}"
  "vcan0 1000000\ncan\x7f 1000000|interface \$'can\\177' (@SRC@): found a control character, ${rule}"
  # A newline splits the name over two lines: the first has no bitrate.
  "vcan0 1000000\ncan\n0 1000000|bad line from @ORIGIN@: 'can' (expected '<interface> <bitrate>')"
  "vcan0 1000000\ncan1 1e6|bad line from @ORIGIN@: 'can1 1e6' (expected '<interface> <bitrate>')"
  "vcan0 1000000\ncan1 010|bitrate 010 of 'can1' (@SRC@): expected 1..1000000 bit/s without a leading zero"
  "vcan0 1000000\ncan1 0|bitrate 0 of 'can1' (@SRC@): expected 1..1000000 bit/s without a leading zero"
  "vcan0 1000000\ncan1 1000001|bitrate 1000001 of 'can1' (@SRC@): expected 1..1000000 bit/s (classical CAN)"
  "vcan0 1000000\ncan1 18446744073709551617|bitrate 18446744073709551617 of 'can1' (@SRC@): expected 1..1000000 bit/s (classical CAN)"
  "vcan0 1000000\nvcan0 500000|interface 'vcan0' twice (@SRC@)"
)
# Every case on the list root reads; the lines from icub-controller pass the same checks, so a
# sample there (a name, a bitrate, a duplicate, a split line).
sample=("${cases[2]}" "${cases[12]}" "${cases[14]}" "${cases[18]}")
checked=0
for mode in list controller write; do
  if [ "${mode}" = list ]; then set -- "${cases[@]}"; else set -- "${sample[@]}"; fi
  for c in "$@"; do
    lines="${c%%|*}"
    expected="${c#*|}"
    run "${mode}" "${lines}"
    expected=${expected//@SRC@/${src}}
    expected=${expected//@ORIGIN@/${origin}}
    if ((rc != 1)); then
      echo "FAIL: ${mode}: '${lines}': exit status ${rc}, expected 1: ${out}"
      fail=1
    fi
    if [[ ${out} != *"can-up: ERROR: ${expected}"* ]]; then
      echo "FAIL: ${mode}: '${lines}': no 'can-up: ERROR: ${expected}' in: ${out}"
      fail=1
    fi
    if [[ ${out} == *"+ ip "* ]]; then
      echo "FAIL: ${mode}: '${lines}': an ip command before the refusal: ${out}"
      fail=1
    fi
    if [ "${mode}" = write ] && [ -e "${list}" ]; then
      echo "FAIL: write: '${lines}': the list was written despite the refusal"
      fail=1
    fi
    checked=$((checked + 1))
  done
done

# Accepted: 15 characters, and the good line alone brings vcan0 up (the stand-in and sysfs work).
for mode in controller list; do
  run "${mode}" "can0123456789ab 1000000"
  if [[ ${out} != *"can0123456789ab (${src}) does not exist"* ]]; then
    echo "FAIL: ${mode}: a 15-character name refused by its name: ${out}"
    fail=1
  fi
  run "${mode}" "vcan0 1000000"
  if ((rc != 0)) || [[ ${out} != *"+ ip link set vcan0 up"* ]]; then
    echo "FAIL: ${mode}: vcan0 not brought up (exit ${rc}): ${out}"
    fail=1
  fi
done

# The list that --write-list writes is what --from reads, line for line.
run write "vcan0 1000000\ncan1 500000\n"
if ((rc != 0)) || [ "$(cat "${list}" 2>/dev/null)" != $'vcan0 1000000\ncan1 500000' ]; then
  echo "FAIL: --write-list (exit ${rc}): ${out}; the list: $(cat "${list}" 2>&1)"
  fail=1
fi

# --from refuses a link, a NUL byte, and bringing interfaces up from a topology.
ln -sf "${work}/sys/class/net/vcan0/type" "${work}/link"
out=$(bash "${script}" --dry-run --from "${work}/link" 2>&1)
[[ ${out} == *"is not a regular file"* ]] || { echo "FAIL: a link read as the list: ${out}"; fail=1; }
printf 'vcan0\0x 1000000\n' >"${list}"
out=$(ICUB_SYSFS="${work}/sys" bash "${script}" --dry-run --from "${list}" 2>&1)
[[ ${out} == *"holds a NUL byte"* ]] || { echo "FAIL: a NUL byte accepted: ${out}"; fail=1; }
out=$(bash "${script}" some-topology.yaml 2>&1)
[[ ${out} == *"--from FILE, never a topology"* ]] || { echo "FAIL: up from a topology: ${out}"; fail=1; }

((fail == 0)) && echo "can-up.sh: ${checked} bad lists refused before any ip command or list written"
exit "${fail}"
