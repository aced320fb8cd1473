#!/bin/busybox sh
# /init of the vcan guest (tests/vcan/run_guest.sh): Debian's kernel, busybox, the CAN modules
# and the project's static test binaries. Loads can, can-raw, can-dev, vcan (docs/design.md, CAN),
# makes vcan0-vcan8 (up) and vcandown (down), runs every /tests/*_guest binary, then SIL mode 4
# when /sil/icub-sil is there (its own VCAN-SIL line), prints one VCAN-RESULT line and powers off.
/bin/busybox --install -s /bin
mount -t proc proc /proc
mount -t sysfs sys /sys
mount -t devtmpfs dev /dev 2>/dev/null
mount -t tmpfs tmp /tmp
mkdir -p /dev/shm && mount -t tmpfs shm /dev/shm
for m in can can-raw can-dev vcan; do
  insmod /modules/$m.ko || { echo "VCAN-RESULT: FAIL (insmod $m)"; poweroff -f; }
done
for i in 0 1 2 3 4 5 6 7 8; do
  ip link add dev vcan$i type vcan && ip link set vcan$i up || { echo "VCAN-RESULT: FAIL (vcan$i)"; poweroff -f; }
done
ip link add dev vcandown type vcan
export ICUB_VCAN=vcan0 ICUB_VCAN_DOWN=vcandown TMPDIR=/tmp
status=PASS
for t in /tests/*_guest; do
  echo "VCAN-RUN: $t"
  "$t" --gtest_color=no || status=FAIL
done
if [ -x /sil/icub-sil ]; then
  echo "VCAN-RUN: icub-sil sil --mode lockstep"
  t0=$(date +%s)
  if /sil/icub-sil sil --mode lockstep /sil/experiment.yaml --quiet --plant-csv /tmp/plant.csv; then
    echo "VCAN-SIL: PASS ($(( $(date +%s) - t0 )) s in the guest)"
  else
    echo "VCAN-SIL: FAIL ($(( $(date +%s) - t0 )) s in the guest)"; status=FAIL
  fi
fi
echo "VCAN-RESULT: $status"
poweroff -f
