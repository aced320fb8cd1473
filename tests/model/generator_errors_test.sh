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

# A chain with an F/T sensor (fixed joint s, flipped about x) between l1 and s_link, and two
# more revolute joints below it; s_link's inertia is a placeholder diag(0.5, 0.5, 0.5).
cat > "$dir/ft.urdf" <<'URDF'
<robot name="ft">
  <link name="base"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="10" velocity="1"/></joint>
  <link name="l1"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <joint name="s" type="fixed"><parent link="l1"/><child link="s_link"/><origin xyz="0 0 0.5" rpy="3.141592653589793 0 0"/></joint>
  <link name="s_link"><inertial><mass value="2"/><inertia ixx="0.5" ixy="0.001" ixz="0" iyy="0.5" iyz="0" izz="0.5"/></inertial></link>
  <joint name="j2" type="revolute"><parent link="s_link"/><child link="l2"/><origin xyz="0 0 1"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="10" velocity="1"/></joint>
  <link name="l2"><inertial><mass value="3"/><inertia ixx="1" ixy="0" ixz="0" iyy="2" iyz="0" izz="3"/></inertial></link>
  <joint name="j3" type="revolute"><parent link="l2"/><child link="l3"/><origin xyz="0 0 1"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="10" velocity="1"/></joint>
  <link name="l3"><inertial><mass value="4"/><inertia ixx="1" ixy="0" ixz="0" iyy="2" iyz="0" izz="3"/></inertial></link>
</robot>
URDF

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

# F/T sensors must be fixed joints of the URDF; the placeholder inertia a number >= 0.
expect "F/T sensor that is not fixed" "error: $dir/arm.urdf: F/T sensor 'j2' is a revolute joint" -- \
  --urdf "$dir/arm.urdf" --joints j1 --frames tool --ft-sensors tool_joint,j2
expect "F/T sensor that does not exist" "error: $dir/arm.urdf: F/T sensor 'no_such_sensor' is not a <joint>" -- \
  --urdf "$dir/arm.urdf" --joints j1 --frames tool --ft-sensors no_such_sensor
expect "F/T sensor listed twice" "error: $dir/arm.urdf: F/T sensor 'tool_joint' is listed twice" -- \
  --urdf "$dir/arm.urdf" --joints j1 --frames tool --ft-sensors tool_joint,tool_joint
expect "default F/T sensors absent" "error: $dir/arm.urdf: F/T sensor 'l_foot_ft_sensor'" -- \
  --urdf "$dir/arm.urdf" --joints j1 --frames tool
expect "negative placeholder inertia" "--placeholder-inertia '-1'" -- \
  --urdf "$dir/arm.urdf" --joints j1 --frames tool --ft-sensors '' --placeholder-inertia -1
expect "malformed placeholder inertia" "--placeholder-inertia 'abc'" -- \
  --urdf "$dir/arm.urdf" --joints j1 --frames tool --ft-sensors '' --placeholder-inertia abc

# check <description> <header> <fixed string that must appear>...: "kNum..." anywhere, the others
# in the part from kFtSensors on (so that kBodies cannot match them).
check() {
  local what=$1 header=$2
  shift 2
  local part
  part=$(sed -n '/kFtSensors\[/,$p' "$header")
  for pattern in "$@"; do
    local text=$part
    [[ $pattern == kNum* ]] && text=$(cat "$header")
    if [[ $text != *"$pattern"* ]]; then
      echo "FAIL: $what: the header lacks '$pattern'"; fails=$((fails + 1)); return
    fi
  done
  echo "ok: $what"
}
run_ft() {
  "$gen" --urdf "$dir/ft.urdf" --frames s_link --ft-sensors s --header "$dir/ft.hpp" "$@" >/dev/null 2>&1 ||
    { echo "FAIL: the generator failed on ft.urdf with $*"; fails=$((fails + 1)); }
}
# j2 controlled: the sensor carries s_link (2 kg at its origin) and body 2 (l2, with l3 locked).
run_ft --joints j1,j2
check "F/T sensor above a controlled joint" "$dir/ft.hpp" 'kNumFtSensors = 1' \
  '{"s", "s_link", 1,' '      {0.0, 0.0, 0.5}},' $'\n     2.0,\n     {0.0, 0.0, 0.0},' '0x00000004u}' \
  'kNumPlaceholderLinks = 0'
# Everything below locked: l2 and l3 are on the child side too, placed in the sensor frame.
run_ft --joints j1 --placeholder-inertia 0.5
check "F/T sensor with locked joints below" "$dir/ft.hpp" $'\n     9.0,\n     {0.0, 0.0, 1.2222222222222223},' \
  '0x00000000u}' 'kNumPlaceholderLinks = 1' '{"s_link", 1, 2.0,' '{0.0, 0.0, 0.5}, 0.5},'
# j3 controlled, j2 locked: body 2 is l3.
run_ft --joints j1,j3
check "F/T sensor above a locked then a controlled joint" "$dir/ft.hpp" $'\n     5.0,\n' '0x00000004u}'

# And the good case works: j2 locked, l2 and tool lumped into l1.
if "$gen" --urdf "$dir/arm.urdf" --joints j1 --lock j2=0.5 --frames tool --ft-sensors '' --header "$dir/ok.hpp" >/dev/null 2>&1 \
   && grep -q 'kNumBodies = 2' "$dir/ok.hpp" && grep -q '"j2", 0.5' "$dir/ok.hpp"; then
  echo "ok: a valid reduction writes the header"
else
  echo "FAIL: a valid reduction did not write the expected header"; fails=$((fails + 1))
fi
exit $((fails > 0))
