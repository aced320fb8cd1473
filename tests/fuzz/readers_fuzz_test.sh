#!/usr/bin/env bash
# The configuration readers under libFuzzer, ASan and UBSan (readers_fuzz.cpp beside this script:
# the targets and their rules).
#
#   readers_fuzz_test.sh build <clang++> <source dir> <work dir> <static library>...
#       Compiles the readers' sources (SOURCES below) and links them with the libraries (the
#       release build's icub_model, icub_control, icub_hil_controller_node and, for what the
#       last one's object refers to, icub_firmware_if and icub_can_protocol; lld's --gc-sections
#       drops what a reader's file holds besides the reader, and what that would need) into
#       <work dir>/bin/<target>_fuzz, with ccache when there is one. Also
#       writes the dictionary (<work dir>/readers.dict: YAML tokens and every quoted key of the
#       readers and the configuration field lists). Exit 77 (skipped) without clang or libFuzzer.
#   readers_fuzz_test.sh run <source dir> <work dir> <target> <seconds>
#       Runs one target (experiment, scenario, topology, fault, config) for <seconds> from its
#       seeds (the repository's own files of that kind, tests/fuzz/corpus/<target> and the YAML
#       edge cases of tests/fuzz/corpus/yaml) and prints
#       the executions (stat::number_of_executed_units). Longer runs: the same with e.g. 600;
#       the corpus it grows stays in <work dir>/<target>/corpus for the next run. A failing input
#       is saved as <work dir>/<target>/crash-* (or timeout-*, leak-*); reproduce it with
#       <work dir>/bin/<target>_fuzz <that file>.
set -uo pipefail

readonly TARGETS=(experiment scenario topology fault config)

# The readers' sources, compiled here with the fuzzer's instrumentation and the sanitizers; what
# they use comes from the project's static libraries (the model, the controller whose
# constructor checks a configuration, the controller node's start-up checks), as the release
# build made them: a second sanitized build of the Eigen-heavy model and controller would cost
# minutes for code that is not the readers'.
readonly SOURCES=(tests/fuzz/readers_fuzz.cpp firmware_if/topology.cpp hil/sil/fault_scenario.cpp
                  sim/scenario.cpp hil/experiments/push_experiment.cpp hil/runtime/robot_config.cpp
                  firmware_if/yaml_reader.cpp)
# The repository's files of each kind: the seeds.
seed_files_of() {
  case $1 in
    topology) echo firmware_if/topologies/*.yaml ;;
    fault) echo hil/experiments/faults/*.yaml ;;
    scenario) echo sim/scenarios/*.yaml ;;
    experiment) echo hil/experiments/scenarios/*.yaml sim/scenarios/*.yaml ;;
    config) echo hil/runtime/robot.yaml ;;
  esac
}

build() {
  local cxx=$1 src work=$3
  src=$(realpath "$2")  # the fault target keeps the topology's path
  shift 3
  local libs=() l
  for l in "$@"; do
    [ -f "$l" ] || { echo "FAIL: no library $l (build the release preset first)"; exit 1; }
    libs+=("$(realpath "$l")")
  done
  if [ ! -x "$(command -v "$cxx")" ]; then echo "SKIP: no clang++ ($cxx)"; exit 77; fi
  mkdir -p "$work/obj" "$work/bin"
  local launcher=()
  command -v ccache >/dev/null 2>&1 && launcher=(ccache)
  local eigen yaml_libs
  eigen=$(pkg-config --cflags eigen3 2>/dev/null || echo -I/usr/include/eigen3)
  yaml_libs=$(pkg-config --libs yaml-cpp 2>/dev/null || echo -lyaml-cpp)
  # -O0 by default: the build costs half of -O1's CPU time (the Eigen-heavy scenario and
  # experiment files), for 0.6 times -O1's inputs per second; ICUB_FUZZ_OPT=-O1 for long runs.
  # Warnings are the other builds' business; these objects are only for the fuzzer. The flags go
  # through the shell ninja runs (the quotes around the topology's path).
  # shellcheck disable=SC2054,SC2206  # the commas are -fsanitize's; $eigen: pkg-config's words
  local flags=(-std=c++20 "${ICUB_FUZZ_OPT:--O0}" -gline-tables-only -fno-omit-frame-pointer -ffp-contract=off
               -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all
               -ffunction-sections -fdata-sections -w -I"$src" $eigen
               "'-DICUB_FUZZ_TOPOLOGY=\"$src/firmware_if/topologies/icub_1khz.yaml\"'")
  # libFuzzer and lld first: without them nothing below can work.
  printf 'extern "C" int LLVMFuzzerTestOneInput(const unsigned char*, unsigned long) { return 0; }\n' \
    >"$work/probe.cpp"
  if ! "$cxx" -fsanitize=fuzzer,address,undefined -fuse-ld=lld "$work/probe.cpp" \
       -o "$work/probe" >"$work/build.log" 2>&1; then
    echo "SKIP: libFuzzer or lld is not installed (Debian: clang-14, libclang-rt-14-dev, lld-14):"
    tail -3 "$work/build.log"
    exit 77
  fi
  # A ninja file (ninja builds the project too): one object per source, in parallel, rebuilt
  # when it or a header it includes changes (depfiles); one program, linked under each
  # target's name.
  local ninja="$work/build.ninja" s t objs=()
  {
    echo "cxx = ${launcher[*]} $cxx"
    echo "flags = ${flags[*]}"
    echo "libs = ${libs[*]} $yaml_libs"
    echo "rule cxx"
    echo "  command = \$cxx \$flags -MD -MF \$out.d -c \$in -o \$out"
    echo "  depfile = \$out.d"
    echo "  deps = gcc"
    echo "rule link"
    echo "  command = $cxx -fsanitize=fuzzer,address,undefined -fuse-ld=lld -Wl,--gc-sections \$in \$libs -o \$out"
    echo "rule alias"
    echo "  command = ln -sf readers_fuzz \$out"
    for s in "${SOURCES[@]}"; do
      echo "build obj/${s%.cpp}.o: cxx $src/$s"
      objs+=("obj/${s%.cpp}.o")
    done
    echo "build bin/readers_fuzz: link ${objs[*]} | ${libs[*]}"
    for t in "${TARGETS[@]}"; do echo "build bin/${t}_fuzz: alias | bin/readers_fuzz"; done
  } >"$ninja.new"
  # Rewritten only when it changes, so that ninja does not rebuild for nothing.
  cmp -s "$ninja.new" "$ninja" || mv "$ninja.new" "$ninja"
  rm -f "$ninja.new"
  if ! ninja -C "$work" -j "${ICUB_JOBS:-$(nproc)}" >"$work/build.log" 2>&1; then
    echo "FAIL: the fuzz targets do not build:"; grep -m 20 -B 2 -A 8 "error\|FAILED" "$work/build.log"
    exit 1
  fi
  write_dictionary "$src" >"$work/readers.dict"
  echo "ok: ${#TARGETS[@]} targets (${TARGETS[*]}); $(grep -c . "$work/readers.dict") dictionary entries"
}

# libFuzzer's dictionary: YAML's own tokens, edge values, and the keys the readers know (every
# quoted lower-case word of the reader sources and the field lists, visit(), they use).
write_dictionary() {
  local src=$1
  local tokens=(": " "- " "{" "}" "[" "]" ", " "\\x0A" "\\x0A  " "\\x0A    " "\\x0A- " "#" "---" "..." "? " "|"
                ">" "&a " "*a" "!!str " "!!float " "'" "\\\"" "~" "null" "true" "false" "yes"
                ".inf" "-.inf" ".nan" "0x7FF" "-0" "1e308" "1e-320" "4294967296"
                "9223372036854775808" "-1" "0.5" "1000")
  local t
  for t in "${tokens[@]}"; do printf '"%s"\n' "$t"; done
  # shellcheck disable=SC2046  # the file list: one word each
  (cd "$src" && grep -ohE '"[a-z][a-z0-9_]*"' firmware_if/topology.cpp sim/scenario.cpp \
     hil/experiments/push_experiment.cpp hil/sil/fault_scenario.cpp hil/runtime/robot_config.cpp \
     $(grep -rl --include='*.hpp' 'void visit(V' control firmware_if hil/runtime)) | sort -u
}

run() {
  local src=$1 work=$2 target=$3 seconds=$4
  local bin="$work/bin/${target}_fuzz" dir="$work/$target"
  if [ ! -x "$bin" ]; then echo "SKIP: $bin is not built (readers_fuzz_test.sh build)"; exit 77; fi
  # Seeds afresh each run (a file gone from the repository goes from them); the corpus the
  # fuzzer grew stays.
  rm -rf "$dir/seeds"
  mkdir -p "$dir/corpus" "$dir/seeds"
  local f
  for f in $(cd "$src" && seed_files_of "$target"); do cp "$src/$f" "$dir/seeds/"; done
  cp "$src/tests/fuzz/corpus/yaml"/* "$dir/seeds/"
  [ -d "$src/tests/fuzz/corpus/$target" ] && cp "$src/tests/fuzz/corpus/$target"/* "$dir/seeds/"
  # -timeout: an input that takes this long is a hang; -max_len: room to grow past the seeds.
  local max_len=16384 size
  for f in "$dir/seeds"/*; do
    size=$(stat -c %s "$f")
    ((size + 4096 > max_len)) && max_len=$((size + 4096))
  done
  "$bin" -max_total_time="$seconds" -timeout=10 -max_len="$max_len" -seed=1 -print_final_stats=1 \
    -dict="$work/readers.dict" -artifact_prefix="$dir/" "$dir/corpus" "$dir/seeds" \
    >"$dir/fuzz.log" 2>&1
  local rc=$?
  local n
  n=$(grep -oE 'stat::number_of_executed_units: [0-9]+' "$dir/fuzz.log" | grep -oE '[0-9]+$')
  if [ $rc -ne 0 ]; then
    echo "FAIL: the $target reader crashed, hung, threw or broke an invariant:"
    grep -E "reader fuzz:|ERROR: |SUMMARY: |Test unit written|^#[0-9]+.*(NEW|DONE)" "$dir/fuzz.log" | tail -20
    grep -A 30 "ERROR: " "$dir/fuzz.log" | head -40
    for f in "$dir"/crash-* "$dir"/timeout-* "$dir"/leak-* "$dir"/oom-*; do
      [ -f "$f" ] || continue
      echo "--- the input, $f ($(stat -c %s "$f") bytes; control characters shown as ^X):"
      head -c 2000 "$f" | cat -v
      echo
    done
    exit 1
  fi
  echo "ok: $target: ${n:-?} inputs in $seconds s ($(( ${n:-0} / seconds )) per s), corpus $(find "$dir/corpus" -type f | wc -l) files"
}

case ${1:-} in
  build) shift; build "$@" ;;
  run) shift; run "$@" ;;
  *) echo "usage: $0 build <clang++> <source dir> <work dir> | run <source dir> <work dir> <target> <seconds>" >&2; exit 2 ;;
esac
