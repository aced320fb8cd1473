#!/usr/bin/env bash
# Boots Debian's stock kernel under QEMU (software emulation, no KVM needed) with an initramfs of
# busybox, the kernel's CAN modules and the given static test binaries, and passes when the guest
# prints "VCAN-RESULT: PASS" (tests/vcan/guest_init.sh). The kernel package comes from Debian's
# archive (toolchain/fetch-vcan-kernel.sh, cached); qemu-system-x86 and busybox-static from
# toolchain/install-deps.sh.
# With --sil, the guest also runs SIL mode 4 (`icub-sil sil --mode lockstep EXPERIMENT`: the plant
# and the controller over vcan0-8 in lockstep, hil/sil/sil_modes.hpp) after the tests, then SIL
# mode 3 time-dilated (icub-controller and the plant paced over vcan0-8, the wall clock stretched
# by twice the slowdown mode 4 measured, at least 10x), and must report "VCAN-SIL: PASS" and
# "VCAN-SIL3: PASS" (the robot recovered) too.
# Usage: run_guest.sh <work dir> [--sil <static icub-sil> <static icub-controller> <experiment>]
#                     <static test binary>...
set -uo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
work=$(mkdir -p "$1" && cd "$1" && pwd); shift
sil=; sil_controller=; sil_experiment=
if [ "${1:-}" = --sil ]; then
  sil=$2; sil_controller=$3; sil_experiment=$4; shift 4
  [ -x "$sil" ] || { echo "FAIL: static icub-sil $sil missing"; exit 1; }
  [ -x "$sil_controller" ] || { echo "FAIL: static icub-controller $sil_controller missing"; exit 1; }
  [ -f "$sil_experiment" ] || { echo "FAIL: experiment $sil_experiment missing"; exit 1; }
fi
for t in "$@"; do [ -x "$t" ] || { echo "FAIL: test binary $t missing"; exit 1; }; done
command -v qemu-system-x86_64 >/dev/null || { echo "FAIL: qemu-system-x86_64 missing (toolchain/install-deps.sh installs qemu-system-x86)"; exit 1; }
[ -x /bin/busybox ] || { echo "FAIL: /bin/busybox missing (busybox-static)"; exit 1; }
kernel_dir=$("$here/../../toolchain/fetch-vcan-kernel.sh") || { echo "FAIL: no kernel for the vcan guest"; exit 1; }
vmlinuz=$(ls "$kernel_dir"/boot/vmlinuz-* | head -1)
modules=$(ls -d "$kernel_dir"/lib/modules/*/kernel)

root="$work/root"
rm -rf "$root" && mkdir -p "$root"/{bin,modules,tests,proc,sys,dev,tmp}
cp /bin/busybox "$root/bin/busybox"
cp "$modules/net/can/can.ko" "$modules/net/can/can-raw.ko" "$modules/drivers/net/can/dev/can-dev.ko" \
   "$modules/drivers/net/can/vcan.ko" "$root/modules/"
for t in "$@"; do cp "$t" "$root/tests/$(basename "$t")_guest"; done
if [ -n "$sil" ]; then
  mkdir -p "$root/sil" && cp "$sil" "$root/sil/icub-sil" && cp "$sil_controller" "$root/sil/icub-controller" &&
    cp "$sil_experiment" "$root/sil/experiment.yaml"
fi
cp "$here/guest_init.sh" "$root/init" && chmod +x "$root/init"
(cd "$root" && find . | /bin/busybox cpio -o -H newc 2>/dev/null | gzip -1 >"$work/initrd.gz")

echo "vcan guest: $(basename "$vmlinuz"), $(du -h "$work/initrd.gz" | cut -f1) initramfs, $# test binaries${sil:+, SIL modes 4 and 3}"
start=$(date +%s)
# The guest's clock counts instructions (-icount: 1 ns each) and skips its idle time
# (sleep=off): its timers fire on time whatever else the host runs, so the paced mode's checks
# do not depend on the host's load, and waiting costs no wall time.
timeout 600 qemu-system-x86_64 -m 512 -smp 1 -icount shift=0,sleep=off -nographic -no-reboot -kernel "$vmlinuz" \
  -initrd "$work/initrd.gz" -append "console=ttyS0 quiet panic=-1" </dev/null >"$work/console.log" 2>&1
rc=$?
# The guest's own output, without the firmware's screen control codes.
grep -aE "^\[|VCAN-|^icub-sil|^icub-controller|^runner|^  |\[ *(RUN|OK|FAILED|PASSED|SKIPPED) *\]|^\[socketcan\]|Failure|Expected|Which is|actual" "$work/console.log" \
  | grep -av "^\[ *[0-9]*\.[0-9]*\]" | sed 's/\r$//'
echo "vcan guest: $(( $(date +%s) - start )) s"
if grep -aq "VCAN-RESULT: PASS" "$work/console.log" &&
   { [ -z "$sil" ] || { grep -aq "VCAN-SIL: PASS" "$work/console.log" &&
                        grep -aq "VCAN-SIL3: PASS" "$work/console.log"; }; }; then exit 0; fi
echo "FAIL: the guest did not report success (qemu exit $rc); the console is in $work/console.log:"
tail -30 "$work/console.log"
exit 1
