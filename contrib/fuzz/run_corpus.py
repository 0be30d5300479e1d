#!/usr/bin/python3
"""Runs pfem_cut on every case of a corpus made by make_corpus.py.

    contrib/fuzz/run_corpus.py PFEM_CUT CORPUS_DIR [--make] [--subset N] [--jobs J] [--work DIR]

--make first writes the corpus into CORPUS_DIR (make_corpus.py, fixed seed);
--subset N runs N cases: the first of every category, then every k-th case;
--only CATEGORY runs that category only (repeatable); --jobs J runs J cases
at a time (default 1).

A case passes when pfem_cut
  * ends within 5 s of CPU time (user + system; a wall-clock limit of 30 s
    stops a hang: the machine may be shared) and is not killed by a signal;
  * for "fail" cases: exits with code 2, writes exactly one line to stderr,
    "pfem_cut: error in FILE: ...", containing one of the case's `names`,
    writes nothing to stdout and creates no output folder;
  * for "either" cases, run with Time/Number of steps = 0: exits with 0 and
    an empty stderr, or is refused as a "fail" case would be (any name).
Prints one line per failing case and the counts per category; exit code 0
when every case passes.
"""
import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import threading
import time
from concurrent.futures import ThreadPoolExecutor

CPU_LIMIT = 5.0
WALL_LIMIT = 30.0
ALARMING = re.compile(r"\bnan\b|\binf\b|error|exception|abort|terminat|assert|segmentation|core dumped",
                      re.IGNORECASE)


def run_case(pfem_cut, corpus, work, case):
    prm = os.path.join(corpus, case["file"])
    out = case.get("keep_output") or os.path.join(work, "out_" + case["file"][:-4])
    shutil.rmtree(os.path.join(work, "out_" + case["file"][:-4]), ignore_errors=True)
    args = [pfem_cut, prm]
    if not case.get("keep_output"):
        args += ["--set", "Output/Output directory=" + out]
    if case["expect"] == "either" or not case.get("keep_steps"):
        args += ["--set", "Time/Number of steps=0"]
    start = time.time()
    rc, stdout, stderr, cpu = run_timed(args)
    wall = time.time() - start
    problems = judge(case, prm, rc, stdout.decode("utf-8", "replace"), stderr.decode("utf-8", "replace"),
                     os.path.exists(out))
    if cpu > CPU_LIMIT:
        problems.append(f"{cpu:.1f} s of CPU time")
    if rc == 0:
        shutil.rmtree(out, ignore_errors=True)
    return problems, rc, cpu, wall, stderr.decode("utf-8", "replace").strip()


def run_timed(args):
    """Exit code (negative: the signal; "timeout"), stdout, stderr and the CPU
    seconds (user + system) of one run."""
    p = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    out, err = [], []
    readers = [threading.Thread(target=lambda f, b: b.append(f.read()), args=(f, b))
               for f, b in ((p.stdout, out), (p.stderr, err))]
    for r in readers:
        r.start()
    timer = threading.Timer(WALL_LIMIT, p.kill)
    timer.start()
    _, status, usage = os.wait4(p.pid, 0)
    timed_out = not timer.is_alive()
    timer.cancel()
    p.returncode = os.waitstatus_to_exitcode(status)
    for r in readers:
        r.join()
    rc = "timeout" if timed_out else p.returncode
    return rc, out[0], err[0], usage.ru_utime + usage.ru_stime


def judge(case, prm, rc, stdout, stderr, out_exists):
    if rc == "timeout":
        return ["no exit within %d s" % WALL_LIMIT]
    if rc < 0:
        return [f"killed by signal {-rc}"]
    if case["expect"] == "either" and rc == 0:
        problems = []
        if stderr.strip():
            problems.append("stderr not empty: " + stderr.strip()[:200])
        if ALARMING.search(stdout):
            problems.append("alarming stdout: " + ALARMING.search(stdout).group(0))
        return problems
    problems = []
    if rc != 2:
        problems.append(f"exit code {rc}")
    lines = stderr.split("\n")
    if stderr.count("\n") != 1 or not stderr.endswith("\n"):
        problems.append(f"{stderr.count(chr(10))} lines on stderr")
    if not lines[0].startswith("pfem_cut: error in " + prm + ": "):
        problems.append("stderr does not start with 'pfem_cut: error in FILE: '")
    if case["expect"] == "fail" and not any(n in lines[0] for n in case["names"]):
        problems.append("message names none of " + repr(case["names"]))
    if stdout:
        problems.append("stdout not empty: " + stdout.strip()[:200])
    if out_exists:
        problems.append("output folder created")
    return problems


def subset(cases, n):
    chosen, seen = [], set()
    for case in cases:
        if case["category"] not in seen:
            seen.add(case["category"])
            chosen.append(case)
    rest = [c for c in cases if c not in chosen]
    step = max(1, len(rest) // max(1, n - len(chosen)))
    chosen += rest[::step][:max(0, n - len(chosen))]
    return sorted(chosen, key=lambda c: c["file"])


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("pfem_cut")
    ap.add_argument("corpus")
    ap.add_argument("--make", action="store_true", help="write the corpus first (make_corpus.py)")
    ap.add_argument("--subset", type=int, default=0, help="run this many cases only")
    ap.add_argument("--only", action="append", default=[], help="run this category only (repeatable)")
    ap.add_argument("--jobs", type=int, default=1, help="cases run at a time")
    ap.add_argument("--work", default=None, help="folder for the cases' output folders")
    args = ap.parse_args()
    here = os.path.dirname(os.path.abspath(__file__))
    if args.make:
        subprocess.run([sys.executable, os.path.join(here, "make_corpus.py"), args.corpus], check=True)
    with open(os.path.join(args.corpus, "manifest.json")) as f:
        cases = json.load(f)
    if args.only:
        cases = [c for c in cases if c["category"] in args.only]
    if args.subset:
        cases = subset(cases, args.subset)
    work = args.work or os.path.join(args.corpus, "work")
    os.makedirs(work, exist_ok=True)
    totals, failed, max_cpu = {}, 0, 0.0
    start = time.time()
    pfem_cut = os.path.abspath(args.pfem_cut)
    with ThreadPoolExecutor(max_workers=args.jobs) as pool:
        results = list(pool.map(lambda case: run_case(pfem_cut, args.corpus, work, case), cases))
    for case, (problems, rc, cpu, wall, message) in zip(cases, results):
        max_cpu = max(max_cpu, cpu)
        t = totals.setdefault(case["category"], [0, 0, 0])
        t[0] += 1
        t[1] += not problems
        t[2] += rc == 0
        if problems:
            failed += 1
            print(f"FAIL {case['file']} ({case['base']}): {'; '.join(problems)} | exit {rc} | {message[:300]}")
    print(f"{'category':28s} cases passed valid(exit 0)")
    for category, (n, ok, valid) in sorted(totals.items()):
        print(f"{category:28s} {n:5d} {ok:6d} {valid:6d}")
    n = sum(t[0] for t in totals.values())
    print(f"{n - failed}/{n} cases passed, largest CPU time {max_cpu:.2f} s, {time.time() - start:.0f} s in all")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
