#!/usr/bin/env bash
# The parallel assembly sums every matrix entry and residual row in cell
# order (P1CsrLayout::gather_*), so a run must not depend on the number of
# threads: tests/cut2d_short.prm with Solver/Threads = 1 and 2 must give
# byte-identical forces.csv (every force, Newton count and temperature),
# and every predicted CSR layout must have matched the DoFs.
#  usage: assembly_threads.sh PFEM_CUT SOURCE_DIR WORK_DIR
set -euo pipefail
exe=$1; src=$2; work=$3
rm -rf "$work"; mkdir -p "$work"
cd "$src/tests"
for t in 1 2; do
  "$exe" cut2d_short.prm --set "Output/Output directory=$work/threads$t" --set "Output/Quiet=true" \
    --set "Solver/Threads=$t" > "$work/stdout$t.txt" 2>&1 || { cat "$work/stdout$t.txt"; exit 1; }
done
if ! cmp "$work/threads1/forces.csv" "$work/threads2/forces.csv"; then
  diff "$work/threads1/forces.csv" "$work/threads2/forces.csv" | head -10
  echo "forces.csv differs between Solver/Threads = 1 and 2"
  exit 1
fi
# The mechanics' layout is predicted from the cells while deal.II builds
# the triangulation (MixedMechanics::prepare_layout): every prediction of
# this run must match the DoFs (else setup() rebuilds, correct but slower).
for t in 1 2; do
  grep -q '"layout_predictions_failed": 0,' "$work/threads$t/summary.json" &&
    ! grep -q '"layout_predictions_used": 0,' "$work/threads$t/summary.json" ||
    { echo "layout predictions failed or unused:"; grep layout_predictions "$work/threads$t/summary.json"; exit 1; }
done
echo "assembly_threads: forces.csv identical for 1 and 2 threads ($(wc -l < "$work/threads1/forces.csv") lines)"
