#!/usr/bin/env bash
# toolchain/can-up.sh re-checks every interface name from `icub-controller interfaces` by Linux's
# rules and refuses a bad one (exit 1, the name, what breaks the rule, the rule) before any ip
# command, even after good lines. Runs in --dry-run against a stand-in icub-controller and a fake
# sysfs: no root, no interface touched.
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

# can-up.sh --dry-run with the stand-in printing $1; output in ${out}, status in ${rc}.
run() {
  out=$(FAKE_LINES="$1" ICUB_CONTROLLER="${work}/icub-controller" ICUB_SYSFS="${work}/sys" \
    bash "${script}" --dry-run 2>&1)
  rc=$?
}

# Refused: "<lines for the stand-in>|<what the message must hold>". Each bad line follows a good
# one, so a check made while bringing interfaces up would already have printed an ip command.
cases=(
  "vcan0 1000000\n 1000000|interface '' (the built-in default topology): found an empty name, ${rule}"
  "vcan0 1000000\ncan0123456789abc 1000000|interface 'can0123456789abc' (the built-in default topology): found 16 characters, ${rule}"
  "vcan0 1000000\ncan 0 1000000|interface 'can 0' (the built-in default topology): found whitespace, ${rule}"
  "vcan0 1000000\ncan\t0 1000000|interface \$'can\\t0' (the built-in default topology): found whitespace, ${rule}"
  "vcan0 1000000\ncan/0 1000000|interface 'can/0' (the built-in default topology): found '/', ${rule}"
  "vcan0 1000000\n../../x 1000000|interface '../../x' (the built-in default topology): found '/', ${rule}"
  "vcan0 1000000\ncan:0 1000000|interface 'can:0' (the built-in default topology): found ':', ${rule}"
  "vcan0 1000000\n. 1000000|interface '.' (the built-in default topology): found '.', ${rule}"
  "vcan0 1000000\n.. 1000000|interface '..' (the built-in default topology): found '..', ${rule}"
  "vcan0 1000000\n-can0 1000000|interface '-can0' (the built-in default topology): found a leading '-', ${rule}"
  "vcan0 1000000\ncan\x01 1000000|interface \$'can\\001' (the built-in default topology): found a control character, ${rule}"
  "vcan0 1000000\ncan\x7f 1000000|interface \$'can\\177' (the built-in default topology): found a control character, ${rule}"
  # A newline splits the name over two lines: the first has no bitrate.
  "vcan0 1000000\ncan\n0 1000000|bad line from icub-controller interfaces: 'can' (expected '<interface> <bitrate>')"
)
for c in "${cases[@]}"; do
  lines="${c%%|*}"
  expected="${c#*|}"
  run "${lines}"
  if ((rc != 1)); then
    echo "FAIL: '${lines}': exit status ${rc}, expected 1: ${out}"
    fail=1
  fi
  if [[ ${out} != *"can-up: ERROR: ${expected}"* ]]; then
    echo "FAIL: '${lines}': no 'can-up: ERROR: ${expected}' in: ${out}"
    fail=1
  fi
  if [[ ${out} == *"+ ip "* ]]; then
    echo "FAIL: '${lines}': an ip command before the refusal: ${out}"
    fail=1
  fi
done

# Accepted: 15 characters, and the good line alone brings vcan0 up (the stand-in and sysfs work).
run "can0123456789ab 1000000"
if [[ ${out} != *"can0123456789ab (the built-in default topology) does not exist"* ]]; then
  echo "FAIL: a 15-character name refused by its name: ${out}"
  fail=1
fi
run "vcan0 1000000"
if ((rc != 0)) || [[ ${out} != *"+ ip link set vcan0 up"* ]]; then
  echo "FAIL: vcan0 not brought up (exit ${rc}): ${out}"
  fail=1
fi

((fail == 0)) && echo "can-up.sh: ${#cases[@]} bad names refused before any ip command"
exit "${fail}"
