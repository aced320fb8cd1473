#!/usr/bin/env bash
# tests/architecture/function_size.sh on a fixture tree: a function of 101 lines is listed with
# its file, line and length and fails the check, one of 100 passes; a header's function is listed
# once however many files include it; files and headers outside hil/, control/ and firmware_if/
# are not checked; a file that does not compile fails the check; a tree without long functions
# passes.
# Usage: function_size_test.sh CHECK_SCRIPT
# Exit status: 0 pass, 1 fail, 77 no clang-tidy-14 (ctest reports a skip).
set -uo pipefail
check="$1"
tidy="${CLANG_TIDY:-clang-tidy-14}"
if ! command -v "${tidy}" >/dev/null 2>&1; then
  echo "SKIP: ${tidy} not found"
  exit 77
fi
work=$(mktemp -d)
trap 'rm -rf "${work}"' EXIT
fail=0
src="${work}/src" build="${work}/build"
mkdir -p "${src}/control" "${src}/hil" "${src}/sim" "${build}"

# A function whose body spans `lines` lines as clang-tidy counts them (the opening brace's line
# to the closing brace's).
function_of() {
  local name="$1" lines="$2" k
  echo "inline int ${name}(int x) {"
  for ((k = 1; k < lines; ++k)); do echo "  x += ${k};"; done
  echo "}"
}
{
  function_of in_the_header 120
} >"${src}/control/long.hpp"
{
  function_of outside 150
} >"${src}/sim/outside.hpp"
{
  echo '#include "control/long.hpp"'
  echo '#include "sim/outside.hpp"'
  function_of exactly_100 100
  function_of over_by_one 101
} >"${src}/control/a.cpp"
{
  echo '#include "control/long.hpp"'
  function_of short_one 10
} >"${src}/hil/b.cpp"
function_of not_checked 200 >"${src}/sim/c.cpp"

# compile_commands.json as CMake writes it, one "file": line per entry.
write_db() {
  local f first=1
  echo "[" >"${build}/compile_commands.json"
  for f in "$@"; do
    ((first)) || echo "," >>"${build}/compile_commands.json"
    first=0
    cat >>"${build}/compile_commands.json" <<EOF
{
  "directory": "${build}",
  "command": "/usr/bin/c++ -I${src} -std=c++20 -o x.o -c ${src}/${f}",
  "file": "${src}/${f}"
}
EOF
  done
  echo "]" >>"${build}/compile_commands.json"
}

expect() {  # expect WHAT: grep -q pattern in the output
  if ! grep -qE -- "$2" <<<"${output}"; then
    echo "FAIL: $1: no line matching '$2' in:"
    echo "${output}"
    fail=1
  fi
}
expect_not() {
  if grep -qE -- "$2" <<<"${output}"; then
    echo "FAIL: $1: a line matches '$2' in:"
    echo "${output}"
    fail=1
  fi
}

write_db control/a.cpp hil/b.cpp sim/c.cpp
output=$(bash "${check}" "${src}" "${build}" 2 2>&1)
rc=$?
[[ ${rc} == 1 ]] || { echo "FAIL: long functions: exit ${rc}, expected 1"; fail=1; }
expect "the function one line over" "^control/a\.cpp:[0-9]+: 'over_by_one' 101 lines$"
expect_not "the function of exactly 100 lines" "exactly_100"
expect "the header's function" "^control/long\.hpp:1: 'in_the_header' 120 lines$"
[[ $(grep -c "in_the_header" <<<"${output}") == 1 ]] ||
  { echo "FAIL: the header's function is not listed exactly once:"; echo "${output}"; fail=1; }
expect_not "a header outside the folders" "'outside'"
expect_not "a file outside the folders" "not_checked"
expect "the count" "2 function\(s\) over 100 lines"

write_db hil/b.cpp
output=$(bash "${check}" "${src}" "${build}" 2 2>&1)
rc=$?
[[ ${rc} == 1 ]] || { echo "FAIL: the header's long function: exit ${rc}, expected 1"; fail=1; }

function_of in_the_header 30 >"${src}/control/long.hpp"
output=$(bash "${check}" "${src}" "${build}" 2 2>&1)
rc=$?
[[ ${rc} == 0 ]] || { echo "FAIL: a clean tree: exit ${rc}, expected 0:"; echo "${output}"; fail=1; }
expect "a clean tree" "no function over 100 lines"

echo "int broken( {" >"${src}/hil/b.cpp"
output=$(bash "${check}" "${src}" "${build}" 2 2>&1)
rc=$?
[[ ${rc} == 1 ]] || { echo "FAIL: a file that does not compile: exit ${rc}, expected 1"; fail=1; }
expect "a file that does not compile" "clang-tidy failed"

if ((fail == 0)); then
  echo "ok: function_size.sh lists the long functions by file, line and length"
fi
exit "${fail}"
