#!/usr/bin/env bash
# Runs a short scene for the reader tests (fixture readers_run_2d/3d): every
# output on (VTU, HDF5 with XDMF, CSV snapshots, the Newton trace), Output interval chosen so
# that the last step is not a multiple of it (the run writes it too).
#  usage: run_scene.sh PFEM_CUT TESTS_DIR SCENE WORK_DIR STEPS INTERVAL
set -euo pipefail
exe=$1; tests=$2; scene=$3; work=$4; steps=$5; interval=$6
rm -rf "$work"; mkdir -p "$work"
cd "$tests"   # scene files include others by paths relative to tests/
"$exe" "$scene.prm" --set "Output/Output directory=$work/output" --set "Output/Quiet=true" \
  --set "Time/Number of steps=$steps" --set "Output/Output interval=$interval" \
  --set "Output/Write VTU=true" --set "Output/Write HDF5=true" --set "Output/Write CSV snapshots=true" \
  --set "Output/Write Newton trace=true" \
  > "$work/stdout.txt" 2>&1 || { cat "$work/stdout.txt"; exit 1; }
echo "$scene: $steps steps, fields every $interval, written to $work/output"
