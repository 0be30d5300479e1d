#!/usr/bin/env bash
# usage: newton_trace_cutbacks.sh PFEM_CUT SOURCE_DIR WORK_DIR (tests/CMakeLists.txt)
set -euo pipefail
exe=$1; src=$2; work=$3
rm -rf "$work"; mkdir -p "$work"
cd "$src"
"$exe" prm/cut2d.prm --set "Time/Time step=5.32e-6" --set "Time/Number of steps=60" \
  --set "Output/Output directory=$work/output" --set "Output/Output interval=0" --set "Output/Quiet=true" \
  --set "Output/Write Newton trace=true" > "$work/stdout.txt" 2>&1 || { cat "$work/stdout.txt"; exit 1; }
/usr/bin/python3 tests/readers/read_newton_trace.py "$work/output" --expect-failed-attempts --expect-inverted
