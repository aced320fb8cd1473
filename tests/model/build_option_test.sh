#!/usr/bin/env bash
# -DICUB_MODEL_URDF points the build at another URDF: the model is generated at build time and
# compiled in; a bad URDF stops the build with the generator's message.
# Usage: build_option_test.sh <source dir> <reference dir> <icub-model-gen>. Exit 77 (skipped)
# without the reference. The sub-builds use the generator already built and compile only the
# model's one source that includes the generated header (model.cpp), to stay quick.
set -uo pipefail
src=$1 ref="$2/model.urdf" gen=$3
if [ ! -f "$ref" ]; then
  echo "SKIP: reference URDF not found at $ref (set ICUB_REFERENCE_DIR to the folder holding it)"
  exit 77
fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
object=model/CMakeFiles/icub_model.dir/model.cpp.o
common=(-G Ninja -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS_DEBUG=-O0 -DICUB_BUILD_HOST_TOOLS=OFF -DICUB_BUILD_GENERATOR=OFF
        -DICUB_MODEL_GEN_EXECUTABLE="$gen")

# 1. The reference URDF through the option gives the committed header, and the model compiles.
cmake -S "$src" -B "$work/good" "${common[@]}" -DICUB_MODEL_URDF="$ref" >"$work/good.log" 2>&1 &&
  cmake --build "$work/good" --target "$object" >>"$work/good.log" 2>&1 || {
  echo "FAIL: build with ICUB_MODEL_URDF=$ref failed:"; tail -30 "$work/good.log"; exit 1; }
generated="$work/good/generated_model/model/generated/icub_model_data.hpp"
cmp -s "$generated" "$src/model/generated/icub_model_data.hpp" || {
  echo "FAIL: the build-time model differs from the committed one:"
  diff -u "$src/model/generated/icub_model_data.hpp" "$generated" | head -20; exit 1; }
grep -q "generated_model" "$work/good/build.ninja" || { echo "FAIL: the generated include dir is not used"; exit 1; }
echo "ok: ICUB_MODEL_URDF regenerates the model at build time and compiles it"

# 2. A malformed URDF stops the build, and the message names the file.
printf '<robot name="x"><link name="a">\n' >"$work/bad.urdf"
cmake -S "$src" -B "$work/bad" "${common[@]}" -DICUB_MODEL_URDF="$work/bad.urdf" >"$work/bad.log" 2>&1
if cmake --build "$work/bad" --target "$object" >>"$work/bad.log" 2>&1; then
  echo "FAIL: the build went on with a malformed URDF"; exit 1
fi
grep -q "error: $work/bad.urdf: cannot parse URDF" "$work/bad.log" || {
  echo "FAIL: the build failed without the generator's message:"; tail -20 "$work/bad.log"; exit 1; }
echo "ok: a malformed URDF stops the build: $(grep -m1 "error: $work/bad.urdf" "$work/bad.log")"
