#!/usr/bin/env bash
# The demo: installs the dependencies, builds the release preset and runs the software-in-the-loop
# executable build/release/bin/icub-sil: by default the paper's push-recovery experiment
# (hil/experiments/scenarios/paper_push_recovery.yaml: one foot, a lateral push on the chest, a step) in
# software-in-the-loop over CAN (lockstep: the controller behind its CAN interface, nine virtual
# buses, the simulator's virtual boards), logging to build/demo/push_recovery.csv, the buses'
# frames to build/demo/push_recovery.log (candump -l) and plotting the paper's figures to
# build/demo/push_recovery.png. Extra arguments go to icub-sil unchanged instead (no default files
# then):
#   toolchain/run-demo.sh --help
#   toolchain/run-demo.sh push-recovery --model lip --no-step --csv push.csv
# Environment: ICUB_JOBS (parallel build jobs, default nproc), ICUB_SKIP_DEPS=1.
set -euo pipefail

cd "$(dirname "${BASH_SOURCE[0]}")/.."
JOBS="${ICUB_JOBS:-$(nproc)}"
SIL=build/release/bin/icub-sil

if [[ "${ICUB_SKIP_DEPS:-0}" != 1 ]]; then
  toolchain/install-deps.sh
fi
cmake --preset release
# Only what icub-sil needs, not the tests and benchmarks.
cmake --build --preset release --parallel "${JOBS}" --target icub-sil

if [[ ! -x "${SIL}" ]]; then
  echo "run-demo: ERROR: ${SIL} was not built" >&2
  exit 1
fi
if [[ $# -gt 0 ]]; then
  echo "+ ${SIL} $*"
  exec "${SIL}" "$@"
fi

DEMO_DIR=build/demo
mkdir -p "${DEMO_DIR}"
rm -f "${DEMO_DIR}/push_recovery.csv" "${DEMO_DIR}/push_recovery.png" "${DEMO_DIR}/push_recovery.log"
ARGS=(push-recovery hil/experiments/scenarios/paper_push_recovery.yaml --transport can
      --csv "${DEMO_DIR}/push_recovery.csv" --plot "${DEMO_DIR}/push_recovery.png"
      --candump "${DEMO_DIR}/push_recovery.log")
echo "+ ${SIL} ${ARGS[*]}"
status=0
"${SIL}" "${ARGS[@]}" || status=$?
echo "run-demo: log ${DEMO_DIR}/push_recovery.csv (columns: hil/experiments/push_recovery_command.hpp)"
echo "run-demo: CAN frames ${DEMO_DIR}/push_recovery.log (candump -l; e.g. log2asc -I ${DEMO_DIR}/push_recovery.log can0)"
if [[ -s "${DEMO_DIR}/push_recovery.png" ]]; then
  echo "run-demo: plot ${DEMO_DIR}/push_recovery.png"
fi
exit "${status}"
