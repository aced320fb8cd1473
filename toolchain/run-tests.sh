#!/usr/bin/env bash
# shellcheck disable=SC2317  # the stage functions are called indirectly, as "stage_${s}"
# The project's test command (what CI runs through .ci/run).
#
# Stages, each timed, run in this order; a failing stage does not stop the later ones:
#   release  configure + build the `release` preset, run its ctest suite (every label but paced
#            and sweep)
#   asan     configure + build `asan-ubsan`, run the tests labelled "unit" under ASan/UBSan
#   cross    configure + build `aarch64` (model/ and control/ cross-compiled), check the
#            archives and objects are AArch64 ELF
# Exits non-zero if dependency installation or any stage fails.
#
# Environment:
#   ICUB_TEST_STAGES  comma-separated subset of stages, e.g. "release" or "asan,cross"
#                     (aliases: asan-ubsan = asan, aarch64 = cross); default: all three
#   ICUB_JOBS         parallel build and test jobs; default: nproc
#   ICUB_SKIP_DEPS=1  do not run toolchain/install-deps.sh
set -uo pipefail
exec </dev/null

cd "$(dirname "${BASH_SOURCE[0]}")/.." || exit 1
JOBS="${ICUB_JOBS:-$(nproc)}"
LOG_DIR="build/logs"

say() { printf '\n==> %s\n' "$*"; }
run() {
  echo "+ $*"
  "$@"
}

# Stage selection.
STAGES=()
IFS=',' read -r -a requested <<<"${ICUB_TEST_STAGES:-release,asan,cross}"
for s in "${requested[@]}"; do
  s="${s//[[:space:]]/}"
  case "${s}" in
    release) STAGES+=(release) ;;
    asan | asan-ubsan) STAGES+=(asan) ;;
    cross | aarch64) STAGES+=(cross) ;;
    "") ;;
    *)
      echo "run-tests: unknown stage '${s}' in ICUB_TEST_STAGES (known: release, asan, cross)" >&2
      exit 2
      ;;
  esac
done
((${#STAGES[@]} > 0)) || {
  echo "run-tests: ICUB_TEST_STAGES='${ICUB_TEST_STAGES:-}' selects no stage" >&2
  exit 2
}

# Per-stage results, filled in by the stage functions.
declare -A RESULT=() DURATION=() DETAIL=()

# run_ctest PRESET: runs ctest with output visible and logged; sets CTEST_LINE to its summary line.
CTEST_LINE=""
run_ctest() {
  local preset="$1" log="${LOG_DIR}/ctest-$1.log" rc
  mkdir -p "${LOG_DIR}"
  echo "+ ctest --preset ${preset} -j ${JOBS}"
  ctest --preset "${preset}" -j "${JOBS}" 2>&1 | tee "${log}"
  rc=${PIPESTATUS[0]}
  CTEST_LINE="$(grep -E '^[0-9]+% tests passed, [0-9]+ tests? failed out of [0-9]+' "${log}" | tail -n 1)"
  [[ -n "${CTEST_LINE}" ]] || CTEST_LINE="$(grep -E 'No tests were found' "${log}" | tail -n 1)"
  return "${rc}"
}

# configure_build PRESET: cmake --preset + cmake --build --preset. Sets FAILED_STEP on failure.
# --fresh: the preset's cache variables always apply (a build directory configured before a
# preset changed, e.g. its compiler, would otherwise keep its old cache); ninja still rebuilds
# only what changed.
configure_build() {
  run cmake --preset "$1" --fresh || { FAILED_STEP="configure"; return 1; }
  run cmake --build --preset "$1" --parallel "${JOBS}" || { FAILED_STEP="build"; return 1; }
}

stage_release() {
  configure_build release || return 1
  run_ctest release || { FAILED_STEP="ctest"; return 1; }
}

stage_asan() {
  # The asan-ubsan test preset sets ASAN_OPTIONS and UBSAN_OPTIONS (halt_on_error,
  # print_stacktrace, leak detection, ...); values set in the environment are appended, so they win.
  echo "extra ASAN_OPTIONS='${ASAN_OPTIONS:-}' UBSAN_OPTIONS='${UBSAN_OPTIONS:-}'"
  configure_build asan-ubsan || return 1
  run_ctest asan-ubsan || { FAILED_STEP="ctest (label unit)"; return 1; }
}

# Every static library and object of the cross build must be AArch64 ELF.
CROSS_SUMMARY=""
verify_aarch64() {
  local readelf=readelf bad=0 f machines archives=0 objects=0
  command -v aarch64-linux-gnu-readelf >/dev/null 2>&1 && readelf=aarch64-linux-gnu-readelf
  while IFS= read -r -d '' f; do
    machines="$("${readelf}" -h "${f}" 2>/dev/null | sed -n 's/^ *Machine: *//p' | sort -u | paste -sd,)"
    if [[ "${f}" == *.a ]]; then
      archives=$((archives + 1))
      echo "  ${f#build/aarch64/}: ${machines:-<no ELF members>}"
    else
      objects=$((objects + 1))
    fi
    if [[ "${machines}" != "AArch64" ]]; then
      echo "  NOT AArch64: ${f} (${machines:-not ELF})" >&2
      bad=1
    fi
  done < <(find build/aarch64 \( -name '*.a' -o -name '*.o' \) -not -path '*/CMakeFiles/[0-9]*' -print0)
  if ((archives == 0)); then
    echo "  no static library was built in build/aarch64" >&2
    bad=1
  fi
  f="$(find build/aarch64 -name '*.o' -not -path '*/CMakeFiles/[0-9]*' -print -quit)"
  [[ -z "${f}" ]] || echo "  file ${f#build/aarch64/}: $(file -b "${f}")"
  CROSS_SUMMARY="${archives} archive(s), ${objects} object(s), AArch64: $([[ ${bad} == 0 ]] && echo yes || echo NO)"
  return "${bad}"
}

stage_cross() {
  configure_build aarch64 || return 1
  say "checking the cross-compiled libraries are AArch64"
  verify_aarch64 || { FAILED_STEP="verify"; return 1; }
}

# Dependencies first: nothing else can work without them.
T0=${SECONDS}
if [[ "${ICUB_SKIP_DEPS:-0}" != 1 ]]; then
  say "deps: toolchain/install-deps.sh"
  if ! toolchain/install-deps.sh; then
    echo "run-tests: FAILED: toolchain/install-deps.sh could not install the dependencies" >&2
    exit 1
  fi
fi
echo "host: $(uname -m), $(nproc) cores, jobs ${JOBS}; $(cmake --version | head -n 1); $(g++ --version | head -n 1)"

overall=0
RELEASE_CTEST_LINE=""
LAST_CTEST_LINE=""
for s in "${STAGES[@]}"; do
  say "stage ${s}"
  start=${SECONDS}
  FAILED_STEP=""
  CTEST_LINE=""
  CROSS_SUMMARY=""
  if "stage_${s}"; then
    RESULT[${s}]=PASS
  else
    RESULT[${s}]="FAIL"
    overall=1
  fi
  DURATION[${s}]=$((SECONDS - start))
  detail=""
  [[ -z "${FAILED_STEP}" ]] || detail="failed at ${FAILED_STEP}"
  [[ -z "${CTEST_LINE}" ]] || detail="${detail:+${detail}; }${CTEST_LINE}"
  [[ -z "${CROSS_SUMMARY}" ]] || detail="${detail:+${detail}; }${CROSS_SUMMARY}"
  DETAIL[${s}]="${detail}"
  [[ -z "${CTEST_LINE}" ]] || LAST_CTEST_LINE="${CTEST_LINE}"
  [[ "${s}" != release ]] || RELEASE_CTEST_LINE="${CTEST_LINE}"
  echo "stage ${s}: ${RESULT[${s}]} in ${DURATION[${s}]} s${detail:+ (${detail})}"
done

echo
echo "================================ run-tests summary ================================"
for s in "${STAGES[@]}"; do
  printf '%-8s %-4s %6ss  %s\n' "${s}" "${RESULT[${s}]}" "${DURATION[${s}]}" "${DETAIL[${s}]}"
done
printf '%-8s %-4s %6ss\n' total "$([[ ${overall} == 0 ]] && echo PASS || echo FAIL)" "$((SECONDS - T0))"
echo "==================================================================================="
if ((overall == 0)); then
  echo "run-tests: all stages passed (${STAGES[*]})"
else
  failed=()
  for s in "${STAGES[@]}"; do [[ "${RESULT[${s}]}" == PASS ]] || failed+=("${s}"); done
  echo "run-tests: FAILED stage(s): ${failed[*]}"
fi
# ctest's closing line last (the release suite's when it ran), so it ends the output.
final_line="${RELEASE_CTEST_LINE:-${LAST_CTEST_LINE}}"
[[ -z "${final_line}" ]] || echo "${final_line}"
exit "${overall}"
