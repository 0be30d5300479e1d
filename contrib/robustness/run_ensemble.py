#!/usr/bin/python3
"""Robustness ensemble of the cutting scenes: do the cuts run to the end?

Runs build/pfem_cut on prm/cut2d.prm (and a few times on prm/cut3d.prm) with
--set overrides over
  * initial particle spacings h = 0.2 ... 0.05 mm (most runs at the coarse
    ones), on the regular lattice (seed 0) and on jittered lattices
    (Geometry/Jitter = 0.1, Geometry/Jitter seed = 1, 2, ...),
  * adaptive refinement off and on (TOL, minimum and maximum element size
    relative to h: options of this script),
  * tools: edge radius 0.4 ... 0.02 mm, rake angle -6 ... +10 degrees,
    depth of cut 0.3 and 0.6 mm, Coulomb friction 0 and 0.3,
  * the 3D scene on a few jittered lattices,
and collects per run: completed or not, where it stopped (step, time,
fraction of the travel) and why (the failure line), time-step cut-backs,
Newton iterations per step (median, maximum), line-search cuts, the largest
per-remesh area change, the drift of the total area over the run (first and
last cells/nodes snapshots), the maximum temperature against T_melt, and the
steady cutting and feed forces.  Writes a results CSV, a markdown table and
doc/robustness.md.  If the harness is interrupted (Ctrl-C, SIGTERM), the runs
under way are killed, the page shows what was done, and --resume goes on
from there.

    /usr/bin/python3 contrib/robustness/run_ensemble.py --jobs 2          # the ensemble (~35 min on 2 idle cores)
    /usr/bin/python3 contrib/robustness/run_ensemble.py --quick --jobs 2  # 6 short runs (checks the script)
    /usr/bin/python3 contrib/robustness/run_ensemble.py --list            # the runs, with estimated CPU times
    /usr/bin/python3 contrib/robustness/run_ensemble.py --report-only     # re-render from the run folders
    /usr/bin/python3 contrib/robustness/run_ensemble.py --only 'h0.200' --resume

Each run has its own folder under --out with run.json (what was run, wall
and CPU time, exit code), the program's outputs and its stdout/stderr.  A
run that crashes, hangs (--timeout) or leaves files missing is reported as
such; the ensemble goes on.  The timings are for planning only: the cores
are shared with whatever else runs on the machine.
"""

import argparse
import concurrent.futures
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import threading
import time

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, HERE)

import ensemble_design as design  # noqa: E402
import ensemble_metrics as metrics  # noqa: E402
import ensemble_report as report  # noqa: E402


def parse_arguments():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    p.add_argument("--binary", default="build/pfem_cut", help="pfem_cut executable (default build/pfem_cut)")
    p.add_argument("--out", default="output/robustness", help="folder of the run folders (default output/robustness)")
    p.add_argument("--doc", default=os.path.join(REPO, "doc", "robustness.md"),
                   help="page to write (default doc/robustness.md of this repo)")
    p.add_argument("--quick", action="store_true", help="about 6 short runs, for checking the script")
    p.add_argument("--jobs", type=int, default=2, help="runs at a time (default 2)")
    p.add_argument("--threads", type=int, default=1,
                   help="Solver/Threads of every run (default 1: --jobs runs share the cores)")
    p.add_argument("--only", default=None, help="run only the runs whose name matches this regular expression")
    p.add_argument("--steps-override", type=int, default=None,
                   help="(testing only) Time/Number of steps of every run")
    p.add_argument("--extra-set", action="append", default=[], metavar="KEY=VALUE",
                   help="one more --set of every run, after the ensemble's own (a variant of the ensemble, "
                        "e.g. Remeshing/State transfer=increment); repeatable")
    p.add_argument("--timeout", type=float, default=1200, help="per-run wall-time limit [s] (default 1200)")
    p.add_argument("--refinement-tolerance", type=float, default=20000,
                   help="Remeshing/Refinement tolerance [W/m] of the 2D runs with refinement on (default 20000); "
                        "the 3D runs use it times h [W]")
    p.add_argument("--min-size-factor", type=float, default=0.5,
                   help="Remeshing/Minimum element size = this times h (default 0.5)")
    p.add_argument("--max-size-factor", type=float, default=2.0,
                   help="Remeshing/Maximum element size = this times h (default 2)")
    p.add_argument("--list", action="store_true", help="print the runs with their overrides and stop")
    p.add_argument("--resume", action="store_true", help="skip runs whose folder has a run.json")
    p.add_argument("--report-only", action="store_true", help="run nothing; collect and write the page")
    return p.parse_args()


def selected_runs(args):
    runs = design.quick_runs() if args.quick else design.full_runs()
    if args.only:
        pattern = re.compile(args.only)
        runs = [r for r in runs if pattern.search(r.name)]
    return runs


def child_environment(args):
    env = dict(os.environ)
    for name in ("DEAL_II_NUM_THREADS", "OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS"):
        env[name] = str(args.threads)
    return env


# Process groups of the runs under way: killed if the harness itself is
# interrupted (the runs have their own sessions, so a Ctrl-C or a SIGTERM to
# the harness would not reach them).
LIVE_GROUPS = set()
STOP = threading.Event()


def kill_live_groups():
    for pgid in list(LIVE_GROUPS):
        try:
            os.killpg(pgid, signal.SIGKILL)
        except ProcessLookupError:
            pass


def kill_live_runs(*_):
    """Signal handler of the harness: stop starting runs, kill those under way."""
    STOP.set()
    kill_live_groups()
    raise KeyboardInterrupt


def wait_with_timeout(proc, timeout):
    """Wait for the child (its own rusage via os.wait4); kill its process
    group after timeout seconds.  Returns (exit status, CPU seconds, timed out)."""
    expired = threading.Event()

    def kill():
        expired.set()
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass

    timer = threading.Timer(timeout, kill)
    timer.start()
    LIVE_GROUPS.add(proc.pid)
    try:
        _, status, usage = os.wait4(proc.pid, 0)
    finally:
        timer.cancel()
        LIVE_GROUPS.discard(proc.pid)
    proc.returncode = os.waitstatus_to_exitcode(status)
    return proc.returncode, usage.ru_utime + usage.ru_stime, expired.is_set()


def run_one(run, args):
    """Run one member of the ensemble in its own folder; write run.json."""
    if STOP.is_set():
        return None
    folder = os.path.join(args.out, run.name)
    # A file left by an earlier run of this member would pass for this one's.
    shutil.rmtree(folder, ignore_errors=True)
    os.makedirs(folder, exist_ok=True)
    command = [os.path.abspath(args.binary), os.path.join(REPO, "prm", run.scene)]
    for entry in run.overrides(args, folder) + args.extra_set:
        command += ["--set", entry]
    start = time.time()
    with open(os.path.join(folder, "stdout.txt"), "w") as out, open(os.path.join(folder, "stderr.txt"), "w") as err:
        try:
            proc = subprocess.Popen(command, stdout=out, stderr=err, cwd=REPO, env=child_environment(args),
                                    start_new_session=True)
            code, cpu, timed_out = wait_with_timeout(proc, args.timeout)
        except OSError as e:
            err.write("could not start %s: %s\n" % (command[0], e))
            code, cpu, timed_out = None, 0.0, False
    if STOP.is_set():  # killed by the interruption: no run.json, so that --resume runs it again
        return None
    record = dict(run.as_dict(), command=command[1:], exit_code=code, timed_out=timed_out,
                  wall_seconds=time.time() - start, cpu_seconds=cpu, timeout=args.timeout,
                  started=start, finished=time.time(), commit=args.source_state)
    with open(os.path.join(folder, "run.json"), "w") as f:
        json.dump(record, f, indent=1)
    return record


def run_all(runs, args):
    """Longest first (by estimated cost), --jobs at a time."""
    pending = [r for r in runs if not (args.resume and os.path.exists(os.path.join(args.out, r.name, "run.json")))]
    pending.sort(key=lambda r: -r.estimated_cpu_seconds())
    total = len(pending)
    print("%d runs to do (%d skipped), estimated %.0f CPU s" %
          (total, len(runs) - total, sum(r.estimated_cpu_seconds() for r in pending)), flush=True)
    pool = concurrent.futures.ThreadPoolExecutor(max_workers=max(1, args.jobs))
    try:
        futures = {pool.submit(run_one, r, args): r for r in pending}
        for done, future in enumerate(concurrent.futures.as_completed(futures), 1):
            report_progress(done, total, futures[future], future)
    finally:
        if STOP.is_set():
            kill_live_groups()
        pool.shutdown(wait=True, cancel_futures=True)


def report_progress(done, total, run, future):
    try:
        rec = future.result()
        if rec:
            print("%s [%d/%d] %s: exit %s%s, %.0f s wall, %.0f s CPU" %
                  (time.strftime("%H:%M:%S"), done, total, run.name, rec["exit_code"], " (timeout)" if rec["timed_out"] else "",
                   rec["wall_seconds"], rec["cpu_seconds"]), flush=True)
    except Exception as e:  # the ensemble goes on; the page reports the run as not run
        print("[%d/%d] %s: harness error %r" % (done, total, run.name, e), flush=True)


def collect_safely(run, args):
    """The run's quantities; a run whose files cannot be read is reported, not fatal."""
    try:
        return metrics.collect(run, os.path.join(args.out, run.name))
    except Exception as e:
        return metrics.unreadable(run, "the harness could not read the run folder: %r" % e)


def print_list(runs, args):
    for r in runs:
        print("%-44s %-8s est %5.0f s CPU  %s" %
              (r.name, r.category, r.estimated_cpu_seconds(),
               " ".join("--set '%s'" % s for s in r.overrides(args, os.path.join(args.out, r.name)))))
    print("%d runs, estimated %.0f CPU s (%.1f min with --jobs %d)" %
          (len(runs), sum(r.estimated_cpu_seconds() for r in runs),
           sum(r.estimated_cpu_seconds() for r in runs) / 60 / max(1, args.jobs), args.jobs))


def main():
    args = parse_arguments()
    runs = selected_runs(args)
    if args.list:
        print_list(runs, args)
        return 0
    if not runs:
        print("no run matches --only %r" % args.only)
        return 1
    if not args.report_only:
        if not os.access(args.binary, os.X_OK):
            print("no executable %s: build it first (cmake --build build --target pfem_cut)" % args.binary)
            return 1
        args.source_state = report.source_state()
        signal.signal(signal.SIGTERM, kill_live_runs)
        signal.signal(signal.SIGINT, kill_live_runs)
        try:
            run_all(runs, args)
        except KeyboardInterrupt:
            print("interrupted: the runs under way were killed; the page shows what was done "
                  "(--resume goes on from there)", flush=True)
    results = [collect_safely(r, args) for r in runs]
    report.write_all(results, runs, args)
    print(report.summary_line(results))
    return 0


if __name__ == "__main__":
    sys.exit(main())
