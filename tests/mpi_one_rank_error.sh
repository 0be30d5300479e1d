#!/usr/bin/env bash
# An error that one rank alone finds ends the whole job instead of leaving
# the other ranks waiting in a collective: rank 0 opens the output files,
# and here it cannot continue a run whose newton_trace.csv is shorter than
# the checkpoint needs. Expected: exit code 1 long before the time limit,
# and rank 0's one error line.
#  usage: mpi_one_rank_error.sh PFEM_CUT SOURCE_DIR WORK_DIR MPIEXEC
set -uo pipefail
exe=$1; src=$2; work=$3; mpiexec=$4
rm -rf "$work"; mkdir -p "$work"
cd "$src/tests"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
out="$work/run"
if ! "$exe" cut2d_short.prm --set "Time/Number of steps=4" --set "Output/Checkpoint interval=2" \
     --set "Output/Write Newton trace=true" --set "Output/Output interval=0" --set "Solver/Linear solver=amg" \
     --set "Output/Output directory=$out" --set "Output/Quiet=true" > "$work/first.txt" 2>&1; then
  echo "the one-rank run that writes the checkpoint failed:"; cat "$work/first.txt"; exit 1
fi
: > "$out/newton_trace.csv"
limit=120
timeout -k 10 $limit "$mpiexec" --oversubscribe -np 2 "$exe" --resume "$out" --set "Time/Number of steps=6" \
  > "$work/resume.txt" 2>&1
code=$?
expected="pfem_cut: rank 0: error in $out: cannot continue $out/newton_trace.csv: it has 0 bytes"
if [ "$code" = 124 ]; then
  echo "the 2-rank resume did not end within $limit s (a rank left waiting); terminal:"; cat "$work/resume.txt"; exit 1
fi
if [ "$code" = 0 ] || ! grep -qF "$expected" "$work/resume.txt"; then
  echo "the 2-rank resume: exit code $code (expected non-zero), terminal:"; cat "$work/resume.txt"; exit 1
fi
echo "mpi_one_rank_error: rank 0's error ended both ranks (exit code $code)"
