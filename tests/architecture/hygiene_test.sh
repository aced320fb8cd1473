#!/usr/bin/env bash
# toolchain/check-hygiene.sh on fixtures: each forbidden phrase is caught with its file, line and
# rule; the allowed reference-folder line, generated model data and binary files pass; a tree
# without them passes.
# Usage: hygiene_test.sh CHECK_SCRIPT
set -uo pipefail
check="$1"
work=$(mktemp -d)
trap 'rm -rf "${work}"' EXIT
fail=0

# Each line of notes.md breaks one rule: "<rule> <text>". The phrases are split ("a""b", or
# pieced from the variables below) so that this file itself names none of them.
up="../sha""red"
tag="[M""1]"
cases=(
  "milestone a tag: [M""3] says when it landed"
  "milestone the milestone table"
  "issue the faults of issue"" 7"
  "issue the issue's 1 cm/s"
  "issue what the issue asks"
  "issue see issue"" #12"
  "task as briefed"
  "machine This"" machine's kernel has no CAN"
  "machine On this sha""red 2-core mach""ine it overruns"
  "machine lenient on shared"" machines"
  "machine whatever this container grants"
  "machine errors (this kernel has no CAN)"
  "machine the queries on this kernel"
  "machine 369 s against 523 s here, and"
  "machine Here: host cycle 16.6 us"
  "machine no CAN here (runs in the guest)"
  "machine false here: no AF_CAN"
  "design DESIGN"".md section 9"
  "design DESIGN's chain"
  "design the naming of the design guide"
  "outside in ${up}/reference/icub"
  "outside the URDF (shared/reference/icub)"
  "abspath cd /work/main"
  "abspath in /home/user/icub"
  "abspath under /root/.cache"
)
mkdir -p "${work}/tree/docs" "${work}/tree/model/generated"
: >"${work}/tree/docs/notes.md"
for c in "${cases[@]}"; do echo "${c#* }" >>"${work}/tree/docs/notes.md"; done
# Allowed: the reference folder's default, exactly; generated model data; binary files.
echo "set(ICUB_REFERENCE_DIR \"\${CMAKE_SOURCE_DIR}/${up}/reference/icub\" CACHE PATH" \
  >"${work}/tree/CMakeLists.txt"
echo "// from ${up}/reference/icub (${tag})" >"${work}/tree/model/generated/icub_model_data.hpp"
printf 'DESIG''N.md \0 /wo''rk/ %s\n' "${tag}" >"${work}/tree/docs/figure.bin"
git -C "${work}/tree" init -q && git -C "${work}/tree" add -A

"${check}" "${work}/tree" >"${work}/out.txt"
rc=$?
if ((rc != 1)); then echo "FAIL: exit status ${rc} on the fixture, expected 1"; fail=1; fi
n=0
for c in "${cases[@]}"; do
  n=$((n + 1))
  rule="${c%% *}"
  if ! grep -qF "docs/notes.md:${n}: [${rule}] " "${work}/out.txt"; then
    echo "FAIL: line ${n} ('${c#* }') not reported as docs/notes.md:${n}: [${rule}]"
    fail=1
  fi
done
for f in CMakeLists.txt model/generated/icub_model_data.hpp docs/figure.bin; do
  if grep -q "^${f}:" "${work}/out.txt"; then echo "FAIL: ${f} reported, expected allowed"; fail=1; fi
done

# A variant of the allowed line is not allowed.
echo "set(ICUB_REFERENCE_DIR \"\${CMAKE_SOURCE_DIR}/${up}/other\" CACHE PATH" >>"${work}/tree/CMakeLists.txt"
git -C "${work}/tree" add -A
"${check}" "${work}/tree" >"${work}/out2.txt"
grep -qF "CMakeLists.txt:2: [outside] " "${work}/out2.txt" ||
  { echo "FAIL: a second reference-folder line in CMakeLists.txt not reported"; fail=1; }

# Neutral wording passes.
mkdir -p "${work}/clean"
printf '%s\n' "A kernel without CAN runs the user-space bus." "Measured on: 2 cores, g++ 12." \
  "See docs/design.md, the tick." "the figure here is 0.56 N m" >"${work}/clean/README.md"
git -C "${work}/clean" init -q && git -C "${work}/clean" add -A
if ! "${check}" "${work}/clean" >"${work}/out3.txt"; then
  echo "FAIL: a clean tree reported:"; cat "${work}/out3.txt"; fail=1
fi

if ((fail)); then echo "--- check output on the fixture:"; cat "${work}/out.txt"; exit 1; fi
echo "hygiene check: ${#cases[@]} forbidden phrases caught, allowed lines and clean tree pass"
