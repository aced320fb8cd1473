#!/usr/bin/env bash
# The demo: installs the dependencies, builds the release preset and runs the software-in-the-loop
# executable build/release/hil/icub-sil. Extra arguments go to icub-sil unchanged:
#   toolchain/run-demo.sh --help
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
echo "+ ${SIL} $*"
exec "${SIL}" "$@"
