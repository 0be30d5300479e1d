#!/usr/bin/env bash
# doc/parameters.md is what --print-parameters prints today, and that output
# runs as a .prm file (one step of the default scene).
set -euo pipefail
exe=$1; src=$2; work=$3
mkdir -p "$work"; cd "$work"
bash "$src/contrib/make_parameter_doc.sh" "$exe" "$work/parameters.md"
if ! diff -q "$src/doc/parameters.md" "$work/parameters.md" >/dev/null; then
  echo "FAIL: doc/parameters.md is stale; run contrib/make_parameter_doc.sh"; diff "$src/doc/parameters.md" "$work/parameters.md" | head -20; exit 1
fi
"$exe" --print-parameters > defaults.prm
"$exe" defaults.prm --set "Time/Number of steps=1" --set "Output/Output directory=$work/defaults" --set "Output/Quiet=true"
grep -q '"status": "completed"' "$work/defaults/summary.json"
echo "PASS: doc/parameters.md up to date; the printed defaults run as a .prm"
