#!/usr/bin/env bash
# Builds tests/firmware_if/protocol_fuzz.cpp with clang's libFuzzer, ASan and UBSan, and runs it
# for a bounded time from a seed corpus of valid frames. Exit 77 (skipped) without clang or
# libFuzzer (Debian: clang-14, libclang-rt-14-dev).
# Usage: protocol_fuzz_test.sh <clang++> <source dir> <work dir> <seconds>
set -uo pipefail
cxx=$1 src=$2 work=$3 seconds=$4
if [ ! -x "$(command -v "$cxx")" ]; then echo "SKIP: no clang++ ($cxx)"; exit 77; fi
mkdir -p "$work/corpus"
flags=(-std=c++20 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all -I"$src")
if ! "$cxx" "${flags[@]}" "$src/tests/firmware_if/protocol_fuzz.cpp" "$src/firmware_if/protocol.cpp" \
     -o "$work/protocol_fuzz" 2>"$work/build.log"; then
  if grep -q "libclang_rt.fuzzer\|fuzzer.*not found\|cannot find" "$work/build.log"; then
    echo "SKIP: libFuzzer is not installed:"; tail -3 "$work/build.log"; exit 77
  fi
  echo "FAIL: the fuzz target does not build:"; cat "$work/build.log"; exit 1
fi
# Seeds: one valid frame per message class (identifier LE, DLC, data).
seed() { printf "$2" >"$work/corpus/$1"; }
seed run '\x03\x00\x01\x01'
seed mode '\x04\x00\x02\x09\x03'
seed move '\x05\x00\x07\x1b\x00\x40\x00\x00\xf4\x01'
seed fw '\x90\x00\x08\x5b\x0b\x03\x02\x11\x01\x00\x01'
seed setpoints '\x0f\x01\x08\x66\x6c\x9a\x93\x44\x48\xbc\xb7'
seed feedback '\x30\x01\x08\xf4\x01\x0c\xfe\x00\x40\x00\x00'
seed status '\x33\x01\x08\x03\x00\x00\x01\x10\x40\x00\x00'
seed ft '\xda\x03\x07\xcd\x8c\x9a\x79\x00\x80\x00'
seed quat '\xe4\x05\x08\x00\x40\x00\x00\x00\x00\x00\x00'
seed gyro '\xe0\x05\x06\x5e\x00\x55\xfc\x00\x00'
"$work/protocol_fuzz" -max_total_time="$seconds" -seed=1 -print_final_stats=1 \
  -artifact_prefix="$work/" "$work/corpus" >"$work/fuzz.log" 2>&1
rc=$?
grep -E "^#[0-9]+ +DONE|stat::number_of_executed_units|stat::peak_rss" "$work/fuzz.log"
if [ $rc -ne 0 ]; then echo "FAIL: the decoder crashed or broke an invariant:"; tail -40 "$work/fuzz.log"; exit 1; fi
echo "ok: $(grep -oE 'stat::number_of_executed_units: [0-9]+' "$work/fuzz.log" | grep -oE '[0-9]+$') frames decoded in ${seconds} s without a failure"
