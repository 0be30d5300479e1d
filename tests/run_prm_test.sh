#!/usr/bin/env bash
# Runs one scene test: pfem_cut on tests/NAME.prm, then compares the columns
# listed in tests/NAME.output against the run with numdiff.
#  usage: run_prm_test.sh PFEM_CUT NAME SOURCE_DIR WORK_DIR NUMDIFF [MPIEXEC]
# The stored reference tests/NAME.output is made by tests/extract_results.py
# from the run; tolerances are in tests/NAME.numdiff ("-a ABS -r REL").
# With a file tests/NAME.ranks (a number N), the scene runs on N MPI ranks
# through MPIEXEC.
set -euo pipefail
exe=$1; name=$2; src=$3; work=$4; numdiff=$5; mpiexec=${6:-}
rm -rf "$work"; mkdir -p "$work"
launch=()
if [ -f "$src/$name.ranks" ]; then
  [ -n "$mpiexec" ] || { echo "$name.ranks: no MPIEXEC given"; exit 1; }
  # Open MPI refuses root unless told (the CI machine runs as root).
  export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
  launch=("$mpiexec" --oversubscribe -np "$(cat "$src/$name.ranks")")
fi
# Scene files may include others by paths relative to tests/.
cd "$src"
"${launch[@]}" "$exe" "$src/$name.prm" --set "Output/Output directory=$work/output" --set "Output/Quiet=true" \
  > "$work/stdout.txt" 2>&1 || { cat "$work/stdout.txt"; exit 1; }
/usr/bin/python3 "$src/extract_results.py" "$work/output" "$src/$name.output" > "$work/$name.output"
tol="-a 1e-12 -r 1e-8"
[ -f "$src/$name.numdiff" ] && tol=$(cat "$src/$name.numdiff")
# shellcheck disable=SC2086
"$numdiff" -q -s ' \t\n,:' $tol "$src/$name.output" "$work/$name.output" || {
  echo "numdiff $tol: $src/$name.output differs from $work/$name.output"
  "$numdiff" -s ' \t\n,:' $tol "$src/$name.output" "$work/$name.output" | tail -20
  exit 1; }
echo "$name: matches $name.output ($tol)"
