#!/usr/bin/env bash
# Every unit in UNITS_DIR (toolchain/systemd/*.service.in as written for the prefix /usr/local)
# scores an overall exposure of at most MAX in `systemd-analyze security --offline=true` (0 the
# safest, 10 the most exposed). Exit 77 (skipped) without systemd-analyze.
# Usage: unit_exposure_test.sh UNITS_DIR MAX
set -uo pipefail
dir=$1
max=$2
command -v systemd-analyze >/dev/null 2>&1 || {
  echo "SKIP: no systemd-analyze"
  exit 77
}
cd "${dir}" || exit 1
fail=0
count=0
for unit in *.service; do
  # --offline: the file as it is, no running manager; the threshold is in tenths.
  out=$(systemd-analyze security --offline=true --no-pager "--threshold=$(awk -v m="${max}" 'BEGIN { printf "%d", m * 10 }')" "./${unit}" 2>&1)
  rc=$?
  level=$(sed -n 's/^.*Overall exposure level for [^:]*: \([0-9.]*\).*$/\1/p' <<<"${out}")
  if [ -z "${level}" ]; then
    echo "FAIL: ${unit}: no overall exposure level in: ${out}"
    fail=1
  elif [ "${rc}" -ne 0 ] || awk -v l="${level}" -v m="${max}" 'BEGIN { exit !(l > m) }'; then
    echo "FAIL: ${unit}: exposure ${level} > ${max} (exit ${rc}); what it allows:"
    grep '✗' <<<"${out}"
    fail=1
  else
    echo "${unit}: exposure ${level} (at most ${max})"
  fi
  count=$((count + 1))
done
((count > 0)) || {
  echo "FAIL: no unit in ${dir}"
  fail=1
}
exit "${fail}"
