#!/bin/busybox sh
# /init of the vcan guest (tests/vcan/run_guest.sh): Debian's kernel, busybox, the CAN modules
# and the project's static test binaries. Loads can, can-raw, can-dev, vcan (docs/design.md, SIL modes),
# makes vcan0-vcan8 (up) and vcandown (down), runs every /tests/*_guest binary, then, when
# /sil/icub-sil is there, SIL mode 4 (lockstep; its VCAN-SIL line) and SIL mode 3 time-dilated
# (its VCAN-SIL3 line), prints one VCAN-RESULT line and powers off.
#
# Mode 3 is paced, and the emulated CPU may be slower than real time: the wall clock is
# stretched by a time scale (the controller's period and every logical latency unchanged) taken
# from mode 4's run as the calibration: twice its wall time per simulated second, at least 10.
# The run passes on logical checks only: recovered, and every controller cycle ended inside its
# own period (--strict-latency: its setpoints in the period of the feedback they used); deadline
# misses are reported.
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
  if /sil/icub-sil sil --mode lockstep /sil/experiment.yaml --quiet --plant-csv /tmp/plant.csv \
       >/tmp/mode4.txt 2>&1; then
    echo "VCAN-SIL: PASS ($(( $(date +%s) - t0 )) s in the guest)"
  else
    echo "VCAN-SIL: FAIL ($(( $(date +%s) - t0 )) s in the guest)"; status=FAIL
  fi
  cat /tmp/mode4.txt
  # "  8.473 s simulated in 54.20 s; ..." from the plant's report.
  scale=$(sed -n 's/^ *\([0-9.]*\) s simulated in \([0-9.]*\) s.*/\1 \2/p' /tmp/mode4.txt | head -1 |
          awk '{ s = 2 * $2 / $1; if (s < 10) s = 10; printf "%d", s + 0.999 }')
  [ -n "$scale" ] || scale=10
  echo "VCAN-RUN: icub-sil sil --mode vcan --time-scale $scale (calibrated on mode 4)"
  t0=$(date +%s)
  if /sil/icub-sil sil --mode vcan --time-scale "$scale" --strict-latency --start-delay 20 \
       /sil/experiment.yaml --quiet; then
    echo "VCAN-SIL3: PASS ($(( $(date +%s) - t0 )) s in the guest, time scale $scale)"
  else
    echo "VCAN-SIL3: FAIL ($(( $(date +%s) - t0 )) s in the guest, time scale $scale)"; status=FAIL
  fi
fi
echo "VCAN-RESULT: $status"
poweroff -f
