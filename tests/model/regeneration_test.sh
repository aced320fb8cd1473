#!/usr/bin/env bash
# Regenerating from the reference URDF reproduces the committed model byte for byte.
# Usage: regeneration_test.sh <icub-model-gen> <reference dir> <committed model/generated dir>
# Exit 77 (ctest: skipped) when the reference URDF is absent.
set -euo pipefail
gen=$1 ref_dir=$2 committed=$3
ref="$ref_dir/model.urdf"
if [ ! -f "$ref" ]; then
  echo "SKIP: reference URDF not found at $ref (set ICUB_REFERENCE_DIR to the folder holding it); the committed model is not checked against it"
  exit 77
fi
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
"$gen" --urdf "$ref" --source-name model.urdf --header "$out/icub_model_data.hpp" \
       --reduced-urdf "$out/icub_reduced.urdf"
status=0
for f in icub_model_data.hpp icub_reduced.urdf; do
  if cmp -s "$out/$f" "$committed/$f"; then
    echo "ok: $f reproduces the committed file ($(wc -c < "$committed/$f") bytes)"
  else
    echo "FAIL: regenerated $f differs from model/generated/$f:"
    diff -u "$committed/$f" "$out/$f" | head -40 || true
    status=1
  fi
done
exit $status
