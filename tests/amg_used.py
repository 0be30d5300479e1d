#!/usr/bin/python3
"""Checks the summary.json of a run with Solver/Linear solver = amg: it
solved with amg (amg_solves > 0) and never fell back to UMFPACK
(amg_fallbacks_to_factorization = 0). Exit code 1 otherwise."""
import json
import sys

summary = json.load(open(sys.argv[1]))
solves, fallbacks = summary["amg_solves"], summary["amg_fallbacks_to_factorization"]
print("amg_solves %d (> 0), amg_fallbacks_to_factorization %d (= 0)" % (solves, fallbacks))
sys.exit(0 if solves > 0 and fallbacks == 0 else 1)
