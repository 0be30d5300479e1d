#!/usr/bin/python3
"""Checkpoint and restart of a short cut (doc/user_guide.md, "Checkpoint and
restart", "Stopping a run").

  usage: checkpoint_resume.py PFEM_CUT SCENE.prm WORK_DIR [--set A/B=v]...

1. The scene runs uninterrupted (the reference).
2. It runs with checkpoints, is killed with SIGKILL a few steps after a
   checkpoint, and is continued with --resume: forces.csv and statistics.csv
   must be byte-identical to the reference.
3. It runs again and gets SIGTERM: exit code 143, summary.json status
   "interrupted", a checkpoint; --resume continues it, the files must again
   be byte-identical.
4. --resume on a folder without a checkpoint: one line, exit code 2.
"""
import filecmp
import glob
import json
import os
import shutil
import signal
import subprocess
import sys
import time

exe, scene, work = sys.argv[1], os.path.abspath(sys.argv[2]), sys.argv[3]
extra = sys.argv[4:]
CHECKPOINT_INTERVAL = 4
COMPARED = ["forces.csv", "statistics.csv"]


def fail(message):
    print("FAILED: " + message)
    sys.exit(1)


def command(out, *more):
    return [exe, scene, "--set", "Output/Output directory=" + out, "--set", "Output/Quiet=true", *extra, *more]


def rows(out):
    try:
        with open(os.path.join(out, "forces.csv")) as f:
            return sum(1 for _ in f) - 1
    except FileNotFoundError:
        return 0


def start_and_stop(out, sig, checkpoint_step, rows_after):
    """Starts a run with checkpoints; sends `sig` once checkpoint-<step>.h5
    exists and forces.csv has `rows_after` rows. Returns the exit code."""
    run = subprocess.Popen(command(out, "--set", "Output/Checkpoint interval=%d" % CHECKPOINT_INTERVAL),
                           cwd=os.path.dirname(scene), stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    wanted = os.path.join(out, "checkpoint-%05d.h5" % checkpoint_step)
    while not (os.path.exists(wanted) and rows(out) >= rows_after):
        if run.poll() is not None:
            fail("the run ended (code %d) before the signal; make the scene longer:\n%s"
                 % (run.returncode, run.stdout.read().decode()))
        time.sleep(0.02)
    run.send_signal(sig)
    run.wait()
    return run.returncode


def resume(out):
    done = subprocess.run([exe, "--resume", out], cwd=os.path.dirname(scene),
                          stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    if done.returncode != 0:
        fail("--resume %s: exit code %d\n%s" % (out, done.returncode, done.stdout.decode()))


def compare(out, reference, what):
    for name in COMPARED:
        if not filecmp.cmp(os.path.join(out, name), os.path.join(reference, name), shallow=False):
            fail("%s: %s differs from the uninterrupted run" % (what, name))
    with open(os.path.join(out, "summary.json")) as f:
        summary = json.load(f)
    with open(os.path.join(reference, "summary.json")) as f:
        expected = json.load(f)
    for key in ["status", "steps", "newton_iterations_total", "time_step_cut_backs", "remeshes",
                "particles_inserted", "particles_removed", "steady_cutting_force_mean"]:
        if summary.get(key) != expected.get(key):
            fail("%s: summary.json %s = %s, uninterrupted %s" % (what, key, summary.get(key), expected.get(key)))
    print("%s: %s byte-identical to the uninterrupted run" % (what, ", ".join(COMPARED)))


shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
reference = os.path.join(work, "uninterrupted")
subprocess.run(command(reference), cwd=os.path.dirname(scene), check=True)

killed = os.path.join(work, "killed")
start_and_stop(killed, signal.SIGKILL, 2 * CHECKPOINT_INTERVAL, 2 * CHECKPOINT_INTERVAL + 2)
if len(glob.glob(os.path.join(killed, "checkpoint-*.h5"))) > 2:
    fail("more than the last two checkpoints kept")
resume(killed)
compare(killed, reference, "SIGKILL + --resume")

stopped = os.path.join(work, "sigterm")
code = start_and_stop(stopped, signal.SIGTERM, CHECKPOINT_INTERVAL, CHECKPOINT_INTERVAL + 1)
if code != 143:
    fail("SIGTERM: exit code %d, expected 143" % code)
with open(os.path.join(stopped, "summary.json")) as f:
    status = json.load(f)["status"]
if status != "interrupted":
    fail("SIGTERM: summary.json status '%s', expected 'interrupted'" % status)
print("SIGTERM: exit code 143, status interrupted, newest checkpoint %s"
      % os.path.basename(sorted(glob.glob(os.path.join(stopped, "checkpoint-*.h5")))[-1]))
resume(stopped)
compare(stopped, reference, "SIGTERM + --resume")

empty = os.path.join(work, "empty")
os.makedirs(empty)
bad = subprocess.run([exe, "--resume", empty], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
lines = bad.stderr.decode().strip().splitlines()
if bad.returncode != 2 or len(lines) != 1 or "no checkpoint" not in lines[0]:
    fail("--resume without a checkpoint: exit code %d, stderr %r" % (bad.returncode, lines))
print("--resume without a checkpoint: exit code 2, '%s'" % lines[0])
