#!/usr/bin/python3
"""Checks the summary.json of a run with Solver/Linear solver = amg: it
solved with amg (amg_solves > 0), never fell back to UMFPACK
(amg_fallbacks_to_factorization = 0) and ran on the given number of MPI
ranks (second argument, default 1). Exit code 1 otherwise."""
import json
import sys

summary = json.load(open(sys.argv[1]))
ranks = int(sys.argv[2]) if len(sys.argv) > 2 else 1
solves, fallbacks = summary["amg_solves"], summary["amg_fallbacks_to_factorization"]
ran_on = summary.get("mpi_ranks", 1)
print("amg_solves %d (> 0), amg_fallbacks_to_factorization %d (= 0), mpi_ranks %d (= %d)"
      % (solves, fallbacks, ran_on, ranks))
sys.exit(0 if solves > 0 and fallbacks == 0 and ran_on == ranks else 1)
