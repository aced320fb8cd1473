#!/usr/bin/env bash
# Prints the folder of Debian's stock amd64 kernel (the package linux-image-amd64 depends on),
# downloaded with apt-get and unpacked once into ${ICUB_VCAN_CACHE:-~/.cache/icub-vcan}: the vcan
# guest's kernel and its CAN modules (tests/vcan/run_guest.sh). Debian's archive is the only input.
set -euo pipefail
cache=${ICUB_VCAN_CACHE:-${HOME:-/tmp}/.cache/icub-vcan}
kernel_package() { apt-cache depends linux-image-amd64 2>/dev/null | awk '/Depends: linux-image-/{print $2; exit}'; }
pkg=$(kernel_package)
if [ -z "$pkg" ]; then  # empty package lists on a fresh machine
  sudo=(); [ "$(id -u)" -eq 0 ] || sudo=(sudo -n)
  "${sudo[@]}" apt-get -q -o DPkg::Lock::Timeout=600 update >/dev/null 2>&1 || true
  pkg=$(kernel_package)
fi
[ -n "$pkg" ] || { echo "fetch-vcan-kernel: apt-cache knows no linux-image-amd64 (apt-get update failed?)" >&2; exit 1; }
dir="$cache/$pkg"
if [ ! -f "$dir/.complete" ]; then
  mkdir -p "$cache"
  tmp=$(mktemp -d "$cache/download.XXXXXX")
  (cd "$tmp" && apt-get download "$pkg" >/dev/null 2>&1) || { echo "fetch-vcan-kernel: apt-get download $pkg failed" >&2; rm -rf "$tmp"; exit 1; }
  rm -rf "$dir" && mkdir -p "$dir"
  dpkg-deb -x "$tmp"/*.deb "$dir"
  rm -rf "$tmp"
  touch "$dir/.complete"
fi
echo "$dir"
