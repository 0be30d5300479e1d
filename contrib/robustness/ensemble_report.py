"""The ensemble's results CSV, markdown table and doc/robustness.md.

Every number on the page is computed here from the run folders."""

import csv
import datetime
import os
import subprocess

from ensemble_metrics import is_number

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))

CSV_FIELDS = ["name", "category", "scene", "dim", "h", "seed", "refine", "edge_radius", "rake", "depth", "friction",
              "steps", "status", "failure_kind", "failure", "exit_code", "last_step", "last_time", "travel_fraction",
              "cut_backs", "self_contact_steps", "newton_median", "newton_max", "line_search_cuts", "max_remesh_measure_change",
              "measure_first", "measure_last", "measure_drift", "elastic_change", "drift_beyond_elastic",
              "max_temperature", "t_melt",
              "temperature_over_melt", "cutting_force", "feed_force", "n_nodes", "wall_seconds", "cpu_seconds"]

# (header, key, format) of the page's full table.
TABLE = [("run", "name", "%s"), ("status", "status", "%s"), ("step", "last_step", "%d"),
         ("travel", "travel_fraction", "pct1"), ("cut-backs", "cut_backs", "%d"),
         ("self-contact steps", "self_contact_steps", "%d"),
         ("Newton/step median", "newton_median", "%g"), ("Newton/step max", "newton_max", "%d"),
         ("line-search cuts", "line_search_cuts", "%d"), ("max remesh ΔA", "max_remesh_measure_change", "pct2"),
         ("area drift", "measure_drift", "pct2"), ("elastic", "elastic_change", "pct2"),
         ("drift beyond elastic", "drift_beyond_elastic", "pct2"), ("Tmax [K]", "max_temperature", "%.0f"),
         ("Tmax/Tmelt", "temperature_over_melt", "%.2f"), ("Fc [N]", "cutting_force", "%.0f"),
         ("Ff [N]", "feed_force", "%.0f"), ("nodes", "n_nodes", "%d"), ("wall [s]", "wall_seconds", "%.0f"),
         ("CPU [s]", "cpu_seconds", "%.0f")]


def cell(value, fmt):
    if value is None or (not isinstance(value, str) and not is_number(value)):
        return "–"
    if fmt == "pct1":
        return "%.1f%%" % (100 * value)
    if fmt == "pct2":
        return "%.2f%%" % (100 * value)
    if fmt == "%d":
        return "%d" % round(value)
    return fmt % value


def write_csv(results, path):
    with open(path, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=CSV_FIELDS, extrasaction="ignore")
        writer.writeheader()
        for r in results:
            writer.writerow({k: ("" if r.get(k) is None else r.get(k)) for k in CSV_FIELDS})


def markdown_table(results):
    lines = ["| " + " | ".join(h for h, _, _ in TABLE) + " |", "|" + "---|" * len(TABLE)]
    for r in results:
        row = [cell(r.get(k), f) for _, k, f in TABLE]
        if r["status"] != "completed":
            row[1] = "**%s**" % r["status"]
        lines.append("| " + " | ".join(row) + " |")
    return "\n".join(lines)


def git(*arguments):
    try:
        return subprocess.run(["git", "-C", REPO] + list(arguments), capture_output=True, text=True,
                              timeout=30).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return ""


def source_state():
    """The commit of the repo and whether the program's sources differ from it."""
    head = git("rev-parse", "HEAD") or "unknown"
    dirty = git("status", "--porcelain", "--untracked-files=no", "--", "source", "include", "CMakeLists.txt")
    return head + ("+modified sources" if dirty else "")


def run_source_states(results):
    """Source state (run.json `commit`) -> number of runs made at it."""
    states = {}
    for r in results:
        if r.get("commit"):
            states[r["commit"]] = states.get(r["commit"], 0) + 1
    return states or {source_state(): 0}


def commit_lines(results):
    """One line per source state the runs were made at."""
    lines = []
    for state, n in sorted(run_source_states(results).items()):
        head = state.split("+")[0]
        subject = git("log", "-1", "--format=%s", head)
        if len(subject) > 120:
            subject = subject[:117] + "..."
        count = "%d runs" % n if n else "not recorded in run.json: the repo's commit when the page was written"
        lines.append("* commit `%s` (\"%s\")%s: %s" %
                     (head, subject, ", **with uncommitted changes to the C++ sources**" if "+" in state else "", count))
    return lines


def shown_path(path):
    """A path as the page prints it: relative to the repo when inside it, else its base name."""
    p = os.path.abspath(path)
    return os.path.relpath(p, REPO) if p.startswith(REPO + os.sep) else os.path.basename(p)


def reproduce_command(args):
    parts = ["/usr/bin/python3 contrib/robustness/run_ensemble.py", "--jobs %d" % args.jobs]
    defaults = dict(binary="build/pfem_cut", out="output/robustness", threads=1, timeout=1200,
                    refinement_tolerance=20000, min_size_factor=0.5, max_size_factor=2.0)
    if args.quick:
        parts.append("--quick")
    for key, default in defaults.items():
        value = getattr(args, key)
        if value != default and key not in ("binary", "out"):
            parts.append("--%s %g" % (key.replace("_", "-"), value))
    if shown_path(args.binary) != "build/pfem_cut":
        parts.append("--binary %s" % shown_path(args.binary))
    if args.only:
        parts.append("--only '%s'" % args.only)
    if args.steps_override:
        parts.append("--steps-override %d" % args.steps_override)
    parts += ["--extra-set '%s'" % entry for entry in args.extra_set]
    return " ".join(parts)


def count_line(results, label):
    done = sum(1 for r in results if r["status"] == "completed")
    return "| %s | %d / %d | %s |" % (label, done, len(results), failures_by_kind(results) or "–")


def failures_by_kind(results):
    kinds = {}
    for r in results:
        if r["status"] != "completed":
            kinds[r["failure_kind"] or r["status"]] = kinds.get(r["failure_kind"] or r["status"], 0) + 1
    return ", ".join("%s %d" % (k, n) for k, n in sorted(kinds.items()))


def groups(results):
    """(label, members) of the summary table: category, scene, spacing x
    refinement, and each tool parameter."""
    out = [("all runs", results)]
    for cat in sorted({r["category"] for r in results}):
        out.append(("category %s" % cat, [r for r in results if r["category"] == cat]))
    for dim in sorted({r["dim"] for r in results}):
        for refine in (False, True):
            for h in sorted({r["h"] for r in results if r["dim"] == dim}, reverse=True):
                members = [r for r in results if r["dim"] == dim and r["h"] == h and r["refine"] == refine]
                if members:
                    out.append(("%dD, h = %g mm, refinement %s" % (dim, h, "on" if refine else "off"), members))
    for key, label, unit in (("edge_radius", "edge radius", " mm"), ("rake", "rake", "°"),
                             ("depth", "depth", " mm"), ("friction", "friction", "")):
        tools = [r for r in results if r["category"] == "tool"]
        for v in sorted({r[key] for r in tools}):
            out.append(("tool runs, %s %g%s" % (label, v, unit), [r for r in tools if r[key] == v]))
    return out


def summary_section(results):
    lines = ["## Summary", "", "| runs | completed / total | not completed, by cause |", "|---|---|---|"]
    lines += [count_line(members, label) for label, members in groups(results)]
    drifts = [abs(r["measure_drift"]) for r in results if is_number(r["measure_drift"])]
    changes = [r["max_remesh_measure_change"] for r in results if is_number(r["max_remesh_measure_change"])]
    beyond = [abs(r["drift_beyond_elastic"]) for r in results if is_number(r.get("drift_beyond_elastic"))]
    hot = [r for r in results if is_number(r["temperature_over_melt"]) and r["temperature_over_melt"] > 1 + 1e-9]
    at_bound = [r for r in results if is_number(r["temperature_over_melt"]) and
                1 - 1e-6 <= r["temperature_over_melt"] <= 1 + 1e-9]
    lines += ["", "* largest |area drift| over a run (last snapshot against the first): %s" %
              (cell(max(drifts), "pct2") if drifts else "–"),
              "* largest |area drift beyond the elastic volume change| (the drift minus the last snapshot's "
              "∫ p/K dA / A): %s" % (cell(max(beyond), "pct2") if beyond else "–"),
              "* largest per-remesh area change (summary.json `max_remesh_measure_change`): %s" %
              (cell(max(changes), "pct2") if changes else "–"),
              "* runs whose maximum temperature exceeds T_melt: %d of %d; at T_melt (within 1e-6, the bound on "
              "the plastic heat of a step, doc/thermal.md): %d" % (len(hot), len(results), len(at_bound))]
    touching = [r for r in results if is_number(r.get("self_contact_steps")) and r["self_contact_steps"] > 0]
    lines += ["* runs in which the workpiece touches itself (self-contact active in an accepted step): %d, "
              "of which completed: %d%s" %
              (len(touching), sum(r["status"] == "completed" for r in touching),
               " (%s)" % ", ".join("`%s`: %d steps" % (r["name"], r["self_contact_steps"]) for r in touching)
               if touching else "")]
    return lines


def failed_section(results):
    failed = [r for r in results if r["status"] != "completed"]
    lines = ["## Runs that did not complete", ""]
    if not failed:
        return lines + ["None."]
    for r in failed:
        where = "step %d, t = %.4g s, %s of the travel" % (r["last_step"], r["last_time"] or 0,
                                                            cell(r["travel_fraction"], "pct1"))
        lines.append("* `%s` (%s, %s): %s. %s" % (r["name"], r["status"], where, r["failure_kind"] or r["status"],
                                                  ("`" + r["failure"].replace("`", "'") + "`") if r["failure"]
                                                  else "(no failure line: no summary.json, log.txt or stderr)"))
    return lines


def design_table(results, runs):
    """Runs per category, dimension, spacing and refinement, with their estimated and measured CPU time."""
    estimate = {r.name: r.estimated_cpu_seconds() for r in runs}
    rows = {}
    for r in results:
        key = (r["category"], r["dim"], -r["h"], r["refine"])
        n, est, cpu = rows.get(key, (0, 0.0, 0.0))
        rows[key] = (n + 1, est + estimate.get(r["name"], 0.0), cpu + (r["cpu_seconds"] or 0.0))
    lines = ["| category | dim | h [mm] | refinement | runs | estimated CPU [s] | measured CPU [s] |",
             "|---|---|---|---|---|---|---|"]
    for (cat, dim, h, refine), (n, est, cpu) in sorted(rows.items()):
        lines.append("| %s | %dD | %g | %s | %d | %.0f | %.0f |" % (cat, dim, -h, "on" if refine else "off", n, est, cpu))
    total = [sum(v[i] for v in rows.values()) for i in range(3)]
    lines.append("| all | | | | %d | %.0f | %.0f |" % tuple(total))
    return lines


def design_section(args, results, runs):
    return ["## The runs", ""] + design_table(results, runs) + ["",
            "The estimate (`--list`) orders the runs, longest first (a run that stops early costs less); the "
            "measured CPU time is the children's own (os.wait4).", "",
            "Run names read `<dim>d_h<spacing mm>_s<jitter seed>_<uni|ref>_r<edge radius mm>_g<rake °>_d<depth mm>"
            "_mu<friction>`. Seed 0 is the regular lattice (`Geometry/Jitter = 0`), seeds 1, 2, ... are jittered "
            "lattices (`Geometry/Jitter = 0.1`, `Geometry/Jitter seed`). `Geometry/Subdivisions` = round(3.7/h), "
            "round(1.8/h) (3D: and round(0.3/h)). `ref`: `Remeshing/Adaptive refinement = true`, "
            "`Refinement tolerance` = %g W/m (3D: times h, in W), `Minimum element size` = %g h, "
            "`Maximum element size` = %g h; `uni`: refinement off. The tool's `Tip position` puts the lowest point "
            "of the edge at the depth of cut below the top (1.8 mm) and the tool's front (its leftmost point below "
            "the top) 10 µm clear of x = 3.7 mm; clearance 0°, flank length 0.2 mm as in `prm/cut2d.prm`. "
            "Categories: `spacing` (the paper's tool: edge radius 0.4 mm, rake 0°, depth 0.6 mm, frictionless; "
            "every spacing), `tool` (edge radius, rake, depth and friction at h = 0.2 and 0.1 mm, refinement on), "
            "`contact` (`prm/cut2d_rake6.prm`, rake +6°, edge radius 0.02 mm, 0.05 mm particles, no flank "
            "length, with a 0.3 mm cut: its curled chip lands on the uncut surface near the end of the travel "
            "and slides on it in self-contact), "
            "`3d` (`prm/cut3d.prm`: `3d_h0.200_*_ref` is the scene as shipped, its own 19 × 9 × 2 cloud and "
            "refinement settings, only the jitter seed set; `3d_h0.150_*_uni` a uniform 0.15 mm lattice). Every run: `Output/Quiet = true`, `Output/Output interval = 1000` (snapshots "
            "of the first and the last step only, CSV), no VTU/HDF5 fields, `Solver/Threads = %d`."
            % (args.refinement_tolerance, args.min_size_factor, args.max_size_factor, args.threads),
            "",
            "Columns: *step* and *travel* = the last accepted step and its time over the nominal end time "
            "(`Number of steps` × `Time step`); *cut-backs* = time-step cut-backs; *self-contact steps* = accepted "
            "steps in which self-contact holds a vertex of the workpiece on its own surface (log.txt); *Newton/step* over the accepted "
            "steps (statistics.csv); *line-search cuts* = summary.json `line_search_cuts_total`; *max remesh ΔA* = "
            "summary.json `max_remesh_measure_change` (the largest relative area change of one remesh); *area "
            "drift* = total cell area (3D: volume) of the last snapshot over the first, minus 1 (computed from "
            "cells/nodes-NNNNN.csv, the same as statistics.csv `measure`); *elastic* = the elastic volume change of the "
            "last snapshot, ∫ p/K dA over its area (p the Kirchhoff pressure of the nodes, tension positive, K = "
            "E/(3(1 − 2ν)) of the run's parameters.prm): plastic flow is isochoric, so this is the volume change "
            "that the material itself makes; *drift beyond elastic* = area drift − elastic; *Tmax* = summary.json `max_temperature`, "
            "against Johnson–Cook `Tmelt` of the run's parameters.prm; *Fc*, *Ff* = steady cutting and feed force "
            "(summary.json, mean over the last third of the travel; 3D: of the 0.3 mm slice)."]


def time_spent(results, elapsed):
    """The span of one sitting; runs of several commits (kept by --resume)
    came in several sittings, so their span says nothing: their sum."""
    if len(run_source_states(results)) <= 1:
        return "%.1f min from the start of the first run to the end of the last" % (elapsed / 60)
    total = sum(r["wall_seconds"] for r in results if is_number(r.get("wall_seconds")))
    return ("the runs of each commit made on that commit and kept by `--resume`, %.1f min of run wall time "
            "in all" % (total / 60))


def header_lines(results, args, elapsed):
    head = ", ".join(sorted(state.split("+")[0][:10] for state in run_source_states(results)))
    starts = [r["started"] for r in results if is_number(r.get("started"))]
    when = datetime.datetime.fromtimestamp(min(starts) if starts else datetime.datetime.now().timestamp(),
                                           datetime.timezone.utc).strftime("%Y-%m-%d %H:%M")
    lines = ["# Robustness ensemble of the cutting scenes", ""]
    if args.extra_set and not (args.quick or args.steps_override or args.only):
        lines += ["> **A variant of the ensemble: every run has, after the ensemble's own settings, %s.** "
                  "Produced on commit `%s` by `%s`; the ensemble as the scenes are: "
                  "[robustness.md](robustness.md)." %
                  (", ".join("`%s`" % entry for entry in args.extra_set), head, reproduce_command(args)), ""]
    elif args.quick or args.steps_override or args.only or args.extra_set:
        what = "`--quick` (%d short runs, to check the script)" % len(results) if args.quick else \
            "a partial run (%d runs: `%s`)" % (len(results), reproduce_command(args))
        lines += ["> **This page was produced by %s on commit `%s`.** The full ensemble "
                  "(`/usr/bin/python3 contrib/robustness/run_ensemble.py --jobs 2`) replaces it." % (what, head),
                  ""]
    lines += ["The causes found so far, the stored cases and what became of each: "
              "[failure_classes.md](failure_classes.md).", ""]
    lines += ["Generated by `contrib/robustness/run_ensemble.py`; every number on this page is computed by that "
              "script from the run folders (summary.json, statistics.csv, forces.csv, log.txt, parameters.prm, "
              "the CSV snapshots). Does every cut run to the end of its travel, and if not, where and why does it "
              "stop? This is not a timing benchmark: the times are there to plan the ensemble.", "",
              ] + commit_lines(results) + [
              "* binary: `%s`; runs started (UTC) %s; %d runs, %d at a time, %s; `nproc` = %d" %
              (shown_path(args.binary), when, len(results), args.jobs, time_spent(results, elapsed),
               os.cpu_count() or 0),
              "* per-run time limit %.0f s" % args.timeout, ""]
    return lines


def write_page(results, runs, args, elapsed):
    lines = header_lines(results, args, elapsed) + summary_section(results) + [""] + failed_section(results)
    lines += [""] + design_section(args, results, runs) + ["", "## All runs", "", markdown_table(results), "",
                                            "## Reproduce", "", "```", reproduce_command(args), "```",
                                            "", "`--list` prints every run with its `--set` overrides and its "
                                            "estimated CPU time; `--report-only` re-renders this page from the run "
                                            "folders; `--resume` skips the runs that have a run.json.", ""]
    os.makedirs(os.path.dirname(os.path.abspath(args.doc)), exist_ok=True)
    with open(args.doc, "w") as f:
        f.write("\n".join(lines))


def ensemble_span(results):
    """Wall time from the start of the first run to the end of the last [s]."""
    starts = [r["started"] for r in results if is_number(r.get("started"))]
    ends = [r["finished"] for r in results if is_number(r.get("finished"))]
    return (max(ends) - min(starts)) if starts and ends else 0.0


def write_all(results, runs, args):
    elapsed = ensemble_span(results)
    os.makedirs(args.out, exist_ok=True)
    write_csv(results, os.path.join(args.out, "results.csv"))
    with open(os.path.join(args.out, "results.md"), "w") as f:
        f.write(markdown_table(results) + "\n")
    write_page(results, runs, args, elapsed)
    print("wrote %s, %s, %s" % (os.path.join(args.out, "results.csv"), os.path.join(args.out, "results.md"),
                                args.doc))


def summary_line(results):
    done = sum(1 for r in results if r["status"] == "completed")
    return "%d / %d runs completed%s" % (done, len(results),
                                         "; not completed: " + failures_by_kind(results) if done < len(results) else "")
