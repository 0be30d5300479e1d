#!/usr/bin/python3
"""Checks newton_trace.csv of a run (Output/Write Newton trace) against the
run's own statistics.csv, log.txt and parameters.prm:
  * every accepted step has one converged attempt, after its failed ones;
    its 'accepted' iterates are iterations 0..n with n = newton_iterations
    of statistics.csv, and their residuals are the ones the log line prints
    (to its 2 significant digits: relative 6%, or both below 1e-12);
  * the last iterate of a converged attempt is below Residual tolerance;
  * a 'halved' iterate, and an 'inverted' one (not assembled: the correction
    inverts a cell), is followed by the same iteration at half its step
    length; an 'inverted' or 'reset' row has no residual;
  * the largest nodal residual does not exceed the displacement residual it
    is part of (relative 1e-12);
  * with a rigid tool every row has a finite tool distance, without one none.
With --expect-failed-attempts, at least one step must have had a failed
attempt (a Δt cut-back), and with --expect-inverted at least one iterate
must have been halved for an inverted cell, so that those rows are checked
too.
Exit code 1 on the first mismatch.
usage: read_newton_trace.py OUTPUT_DIR [--expect-failed-attempts] [--expect-inverted]"""
import csv
import math
import os
import re
import sys

out = sys.argv[1]
expect_failed = "--expect-failed-attempts" in sys.argv[2:]
expect_inverted = "--expect-inverted" in sys.argv[2:]


def fail(message):
    print("FAILED: " + message)
    sys.exit(1)


rows = list(csv.DictReader(open(os.path.join(out, "newton_trace.csv"))))
stats = {int(r["step"]): int(r["newton_iterations"]) for r in csv.DictReader(open(os.path.join(out, "statistics.csv")))}
prm = open(os.path.join(out, "parameters.prm")).read()
tol = float(re.search(r"set Residual tolerance\s*=\s*(\S+)", prm).group(1))
with_tool = re.search(r"set Rigid tool\s*=\s*true", prm) is not None
logged = {}
for line in open(os.path.join(out, "log.txt")):
    m = re.match(r"step (\d+) .*Newton \d+: ([-+0-9.e ]+?)\s+(Fc=|nodes)", line)
    if m:
        logged[int(m.group(1))] = [float(x) for x in m.group(2).split()]

by_step = {}
for r in rows:
    by_step.setdefault(int(r["step"]), []).append(r)
if sorted(by_step) != sorted(stats):
    fail("steps in the trace %s, in statistics.csv %s" % (sorted(by_step)[:5], sorted(stats)[:5]))

halved = 0
for step, rs in by_step.items():
    attempts = sorted({int(r["attempt"]) for r in rs})
    if attempts != list(range(1, len(attempts) + 1)):
        fail("step %d: attempts %s" % (step, attempts))
    converged = [a for a in attempts if all(r["converged"] == "1" for r in rs if int(r["attempt"]) == a)]
    if converged != [attempts[-1]]:
        fail("step %d: converged attempts %s of %s" % (step, converged, attempts))
    last = [r for r in rs if int(r["attempt"]) == attempts[-1]]
    accepted = [r for r in last if r["outcome"] == "accepted"]
    if [int(r["iteration"]) for r in accepted] != list(range(stats[step] + 1)):
        fail("step %d: accepted iterations %s, statistics.csv %d" % (step, [r["iteration"] for r in accepted], stats[step]))
    residuals = [float(r["residual"]) for r in accepted]
    if not residuals[-1] < tol:
        fail("step %d: last residual %g not below %g" % (step, residuals[-1], tol))
    if step in logged:
        for a, b in zip(residuals, logged[step]):
            if not (abs(a - b) <= 0.06 * abs(b) or (a < 1e-12 and b < 1e-12)):
                fail("step %d: trace residuals %s, log %s" % (step, residuals, logged[step]))
        if len(residuals) != len(logged[step]):
            fail("step %d: %d residuals in the trace, %d in the log" % (step, len(residuals), len(logged[step])))
    for k, r in enumerate(rs):
        if r["outcome"] in ("inverted", "reset") and not math.isnan(float(r["residual"])):
            fail("step %d: %s iterate %s with a residual %s" % (step, r["outcome"], r["iteration"], r["residual"]))
        if r["outcome"] in ("halved", "inverted"):
            halved += 1
            n = rs[k + 1] if k + 1 < len(rs) else None
            if n is None or n["iteration"] != r["iteration"] or \
               abs(float(n["step_length"]) - 0.5 * float(r["step_length"])) > 1e-15:
                fail("step %d: halved iterate %s not followed by half its step" % (step, r["iteration"]))
        if math.isfinite(float(r["tool_distance"])) != with_tool:
            fail("step %d iteration %s: tool distance %s with Rigid tool = %s" % (step, r["iteration"], r["tool_distance"], with_tool))
        ru, largest = float(r["residual_u"]), float(r["largest_node_residual"])
        if not math.isnan(ru) and largest > ru * (1 + 1e-12) + 1e-300:
            fail("step %d iteration %s: largest nodal residual %g above residual_u %g" % (step, r["iteration"], largest, ru))

with_failed = sum(1 for rs in by_step.values() if rs[-1]["attempt"] != "1")
if expect_failed and with_failed == 0:
    fail("no step with a failed attempt")
inverted = sum(1 for r in rows if r["outcome"] == "inverted")
if expect_inverted and inverted == 0:
    fail("no iterate halved for an inverted cell")
print("newton_trace.csv: %d rows, %d steps (%d with failed attempts), %d halved iterates (%d of them inverted), consistent with "
      "statistics.csv and log.txt" % (len(rows), len(by_step), with_failed, halved, inverted))
