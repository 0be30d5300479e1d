#!/usr/bin/env bash
# On two MPI ranks the linear solvers that solve on one rank are refused
# like any bad input: exit code 2, one line on the terminal (from rank 0
# only) naming the parameter and the file, and no output directory. (The
# lines mpiexec adds about the exit code are the launcher's own.)
#  usage: mpi_bad_input.sh PFEM_CUT SOURCE_DIR WORK_DIR MPIEXEC
set -uo pipefail
exe=$1; src=$2; work=$3; mpiexec=$4
rm -rf "$work"; mkdir -p "$work"
cd "$src/tests"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
for solver in umfpack direct gmres; do
  out="$work/$solver"
  "$mpiexec" --oversubscribe -np 2 "$exe" cut2d_short.prm --set "Solver/Linear solver=$solver" \
    --set "Output/Output directory=$out" > "$work/$solver.txt" 2>&1
  code=$?
  expected="pfem_cut: error in cut2d_short.prm: Solver/Linear solver: '$solver' solves on one MPI rank; on 2 ranks use 'amg' or 'auto'"
  if [ "$code" != 2 ] || [ "$(grep '^pfem_cut' "$work/$solver.txt")" != "$expected" ] || [ -e "$out" ]; then
    echo "Linear solver = $solver on 2 ranks: exit code $code (expected 2), output directory $( [ -e "$out" ] && echo written || echo absent), terminal:"
    cat "$work/$solver.txt"
    exit 1
  fi
done
echo "mpi_bad_input: umfpack, direct and gmres refused on 2 ranks (exit 2, one line, no output)"
