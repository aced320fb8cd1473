#!/usr/bin/env bash
# The demo: installs the dependencies, builds the release preset and runs the software-in-the-loop
# executable build/release/hil/icub-sil: by default the balancing controller around the simulator
# with a push (hil/main.cpp), logging to build/demo/balance.csv and plotting build/demo/balance.png.
# Extra arguments go to icub-sil unchanged instead (no default files then):
#   toolchain/run-demo.sh --help
#   toolchain/run-demo.sh balance --push-impulse 2 --csv push.csv
# Environment: ICUB_JOBS (parallel build jobs, default nproc), ICUB_SKIP_DEPS=1.
set -euo pipefail

cd "$(dirname "${BASH_SOURCE[0]}")/.."
JOBS="${ICUB_JOBS:-$(nproc)}"
SIL=build/release/hil/icub-sil

if [[ "${ICUB_SKIP_DEPS:-0}" != 1 ]]; then
  toolchain/install-deps.sh
fi
cmake --preset release
# Only what icub-sil needs (Ninja takes the output path as a target), not the tests and benchmarks.
cmake --build --preset release --parallel "${JOBS}" --target "${SIL#build/release/}"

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
rm -f "${DEMO_DIR}/balance.csv" "${DEMO_DIR}/balance.png"
ARGS=(--csv "${DEMO_DIR}/balance.csv" --plot "${DEMO_DIR}/balance.png")
echo "+ ${SIL} ${ARGS[*]}"
status=0
"${SIL}" "${ARGS[@]}" || status=$?
echo "run-demo: log ${DEMO_DIR}/balance.csv (columns: hil/balance_command.hpp)"
if [[ -s "${DEMO_DIR}/balance.png" ]]; then
  echo "run-demo: plot ${DEMO_DIR}/balance.png"
fi
exit "${status}"
