#!/usr/bin/env bash
# Installs every build and test dependency of the project from Debian 12 packages.
#
# Idempotent and non-interactive. When everything is already installed it only asks dpkg (well
# under a second) and touches neither the network nor the apt lists. Uses sudo only when not root.
#
# Usage: toolchain/install-deps.sh [--check]
#   --check   only report what is missing; exit 1 if anything is.
set -euo pipefail

# One list for the whole project.
PACKAGES=(
  # Build
  build-essential cmake ninja-build g++ file git   # git: the hygiene check scans the files under git
  # Libraries
  libeigen3-dev        # model/, control/ (header-only)
  liburdfdom-dev       # model/gen: URDF reduction and code generation (host, build time)
  libssl-dev           # model/gen: the source URDF's SHA-256 (libcrypto)
  liborocos-kdl-dev    # oracle: KDL dynamics
  libkdl-parser-dev    # oracle: URDF -> KDL tree
  libmujoco-dev        # oracle: MuJoCo kinematics and dynamics
  libtinyxml2-dev      # oracle: URDF text edits for MuJoCo and KDL
  libcli11-dev         # command-line parsing of the executables
  libseccomp-dev       # tests: the units' system-call allow-lists under the programs they run
  libyaml-cpp-dev      # configuration files
  nlohmann-json3-dev   # the JSON reports (bus load, timing, fault matrix)
  # Tests and benchmarks
  libgtest-dev libgmock-dev libbenchmark-dev valgrind
  # Cross-compilation of the embedded libraries
  g++-aarch64-linux-gnu
  # Analysis scripts, QP reference solutions
  python3 python3-numpy python3-matplotlib python3-cvxopt
  python3-yaml         # tests: the malformed-input corpus (tests/tools/malformed_inputs.py)
  # Sanitizers and fuzzing with clang (lld: the readers' fuzz targets drop unused sections);
  # clang-tidy for the function-size check
  clang-14 libclang-rt-14-dev lld-14 clang-tidy-14
  # vcan virtual machine harness (tests/vcan/)
  qemu-system-x86 busybox-static can-utils
)

die() {
  echo "install-deps: ERROR: $*" >&2
  exit 1
}

check_only=0
case "${1:-}" in
  --check) check_only=1 ;;
  "") ;;
  *) die "unknown argument '$1' (usage: $0 [--check])" ;;
esac

command -v dpkg-query >/dev/null 2>&1 ||
  die "dpkg-query not found: this script supports Debian 12 (bookworm) only"

# Return the packages of PACKAGES that are not fully installed ("ii"), one per line.
missing_packages() {
  declare -A state=()
  local pkg st
  # One dpkg-query call for all packages; unknown packages print nothing on stdout.
  while IFS=$'\t' read -r pkg st; do
    [[ "${st}" == "ii"* ]] && state["${pkg}"]=ok
  done < <(dpkg-query -W -f='${Package}\t${db:Status-Abbrev}\n' "${PACKAGES[@]}" 2>/dev/null || true)
  for pkg in "${PACKAGES[@]}"; do
    [[ -n "${state[${pkg}]:-}" ]] || echo "${pkg}"
  done
}

# Debian's stock kernel for the vcan guest (tests/vcan): downloaded once into a cache, not
# installed (toolchain/fetch-vcan-kernel.sh).
fetch_vcan_kernel() {
  local here dir
  here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
  if ((check_only == 1)); then
    return 0
  fi
  # Not fatal here: without it only the vcan test fails, and says why.
  if dir=$("${here}/fetch-vcan-kernel.sh"); then
    echo "install-deps: vcan guest kernel in ${dir}"
  else
    echo "install-deps: WARNING: no kernel package for the vcan guest; the vcan test will fail" >&2
  fi
}

mapfile -t missing < <(missing_packages)
if ((${#missing[@]} == 0)); then
  echo "install-deps: all ${#PACKAGES[@]} packages are installed"
  fetch_vcan_kernel
  exit 0
fi
echo "install-deps: missing ${#missing[@]} package(s): ${missing[*]}"
((check_only == 0)) || exit 1

SUDO=()
if ((EUID != 0)); then
  command -v sudo >/dev/null 2>&1 || die "not root and sudo is not available; run as root: $0"
  SUDO=(sudo -n)
fi

export DEBIAN_FRONTEND=noninteractive
# Wait for a concurrent apt/dpkg run (another checkout installing at the same time) instead of
# failing on the lock.
APT_OPTS=(-y -q --no-install-recommends -o DPkg::Lock::Timeout=600)

echo "install-deps: apt-get update"
"${SUDO[@]}" apt-get -q -o DPkg::Lock::Timeout=600 update ||
  die "apt-get update failed (is the Debian archive reachable?)"

echo "install-deps: apt-get install ${missing[*]}"
"${SUDO[@]}" apt-get install "${APT_OPTS[@]}" "${missing[@]}" ||
  die "apt-get install failed for: ${missing[*]}"

mapfile -t still_missing < <(missing_packages)
((${#still_missing[@]} == 0)) ||
  die "still not installed after apt-get install: ${still_missing[*]}"
echo "install-deps: installed ${missing[*]}"
fetch_vcan_kernel
