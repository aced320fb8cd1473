#!/usr/bin/env bash
# Every bad input stops the generator with a message that names the file and the element.
# Usage: generator_errors_test.sh <icub-model-gen>
set -uo pipefail
gen=$1
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fails=0

# A two-joint arm: base -> j1 -> l1 -> j2 -> l2, with a fixed tool frame.
cat > "$dir/arm.urdf" <<'URDF'
<robot name="arm">
  <link name="base"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="10" velocity="1"/></joint>
  <link name="l1"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="0 0 1"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="10" velocity="1"/></joint>
  <link name="l2"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <joint name="tool_joint" type="fixed"><parent link="l2"/><child link="tool"/><origin xyz="0 0 0.5"/></joint>
  <link name="tool"/>
</robot>
URDF
printf '<robot name="broken"><link name="a">\n' > "$dir/malformed.urdf"

# expect <description> <pattern that the message must contain> -- <generator arguments>
expect() {
  local what=$1 pattern=$2
  shift 3
  local msg
  msg=$("$gen" "$@" --header "$dir/out.hpp" 2>&1)
  local rc=$?
  if [ $rc -eq 0 ]; then
    echo "FAIL: $what: exit code 0"; fails=$((fails + 1))
  elif ! grep -qF -- "$pattern" <<<"$msg"; then
    echo "FAIL: $what: message lacks '$pattern': $msg"; fails=$((fails + 1))
  elif [ -e "$dir/out.hpp" ]; then
    echo "FAIL: $what: a partial output was left"; fails=$((fails + 1)); rm -f "$dir/out.hpp"
  else
    echo "ok: $what -> $msg"
  fi
}

expect "missing file" "$dir/none.urdf" -- --urdf "$dir/none.urdf" --joints j1 --frames tool
expect "malformed URDF" "$dir/malformed.urdf" -- --urdf "$dir/malformed.urdf" --joints a --frames a
expect "unknown controlled joint" "j9" -- --urdf "$dir/arm.urdf" --joints j1,j9 --frames tool
expect "fixed joint as controlled" "tool_joint" -- --urdf "$dir/arm.urdf" --joints j1,tool_joint --frames tool
expect "unknown frame" "no_such_frame" -- --urdf "$dir/arm.urdf" --joints j1,j2 --frames no_such_frame
expect "child before parent" "j2" -- --urdf "$dir/arm.urdf" --joints j2,j1 --frames tool
expect "lock of an unknown joint" "j7" -- --urdf "$dir/arm.urdf" --joints j1 --lock j7=0.1 --frames tool
expect "lock of a controlled joint" "j1" -- --urdf "$dir/arm.urdf" --joints j1 --lock j1=0.1 --frames tool
expect "malformed lock value" "j2" -- --urdf "$dir/arm.urdf" --joints j1 --lock j2=abc --frames tool

# And the good case works: j2 locked, l2 and tool lumped into l1.
if "$gen" --urdf "$dir/arm.urdf" --joints j1 --lock j2=0.5 --frames tool --header "$dir/ok.hpp" >/dev/null 2>&1 \
   && grep -q 'kNumBodies = 2' "$dir/ok.hpp" && grep -q '"j2", 0.5' "$dir/ok.hpp"; then
  echo "ok: a valid reduction writes the header"
else
  echo "FAIL: a valid reduction did not write the expected header"; fails=$((fails + 1))
fi
exit $((fails > 0))
