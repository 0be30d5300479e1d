#!/usr/bin/python3
"""Input-fuzzing corpus for pfem_cut: mutants of the shipped parameter files.

    contrib/fuzz/make_corpus.py OUT_DIR [--source SOURCE_DIR] [--seed N]

writes OUT_DIR/NNNN_<category>.prm and OUT_DIR/manifest.json. Every case has

  expect    "fail": invalid by construction; pfem_cut must refuse it with
            exit code 2 and one line on stderr naming `names` (a parameter,
            or the "Line <N>" of the file for a syntax error);
            "either": a mutation that may leave a valid file (a deleted or
            duplicated line, a truncation outside a subsection, CRLF line
            ends): it must run cleanly with zero steps (exit 0) or be refused
            as above; never crash, hang or exit 1.
  names     substrings of which the error line must contain one.
  overrides --set arguments the runner adds (contrib/fuzz/run_corpus.py).

The mutations are drawn from a fixed seed: the corpus is the same on every
machine. doc/validation.md ("Input fuzzing") gives the counts per category.
"""
import argparse
import json
import os
import random
import re

BASE_FILES = ["prm/cut2d.prm", "prm/cut2d_rake6.prm", "prm/cut3d.prm",
              "prm/validation/cook_membrane.prm", "prm/validation/prandtl_punch.prm",
              "prm/validation/uniaxial_2d.prm", "prm/validation/uniaxial_3d.prm",
              "prm/validation/upsetting_remesh.prm"]

# Free-text parameters: any string is a valid value.
FREE_TEXT = {"Output directory"}

SET_LINE = re.compile(r"^(\s*)set\s+(.+?)\s*=\s*(.*?)\s*$")


class Scene:
    """A parameter file as lines, with the section path of every `set`."""

    def __init__(self, path, text):
        self.path = path
        self.lines = text.split("\n")
        self.sets = []        # (line index, section path, name, value)
        self.structure = []   # (line index, "subsection" | "end")
        self.values = {}      # "A/B/Name" -> value
        stack = []
        for i, line in enumerate(self.lines):
            s = line.strip()
            if s.startswith("subsection "):
                stack.append(s[len("subsection "):].strip())
                self.structure.append((i, "subsection"))
            elif s == "end":
                stack.pop()
                self.structure.append((i, "end"))
            else:
                m = SET_LINE.match(line)
                if m:
                    self.sets.append((i, "/".join(stack), m.group(2), m.group(3)))
                    self.values["/".join(stack + [m.group(2)])] = m.group(3)
        self.dim = int(self.values.get("Dimension", "2"))
        self.tool = self.values.get("Physics/Rigid tool", "false") == "true"
        self.box = self.values.get("Geometry/Shape", "box") == "box"
        self.remeshing = self.values.get("Remeshing/Interval", "1") != "0"
        self.thermal = self.values.get("Thermal/Enabled", "false") == "true"

    def text(self, lines=None):
        return "\n".join(self.lines if lines is None else lines)

    def with_value(self, section, name, value):
        """The file with Section/Name = value: replaced where the file sets
        it, else appended in its own subsection blocks."""
        for i, sec, n, _ in self.sets:
            if sec == section and n == name:
                lines = list(self.lines)
                indent = re.match(r"^\s*", lines[i]).group(0)
                lines[i] = f"{indent}set {name} = {value}"
                return self.text(lines)
        parts = section.split("/") if section else []
        block = [f"subsection {p}" for p in parts] + [f"set {name} = {value}"] + ["end"] * len(parts)
        return self.text(self.lines + block + [""])

    def set_line_number(self, section, name):
        for i, sec, n, _ in self.sets:
            if sec == section and n == name:
                return i + 1
        return None


def numeric(value):
    try:
        [float(v) for v in value.replace(",", " ").split()]
        return bool(value.strip())
    except ValueError:
        return False


class Corpus:
    def __init__(self, seed):
        self.rng = random.Random(seed)
        self.cases = []

    def add(self, category, scene, text, expect, names, overrides=(), binary=None):
        self.cases.append({"category": category, "base": scene.path if scene else None,
                           "expect": expect, "names": list(names), "overrides": list(overrides),
                           "text": text, "binary": binary})

    def pick(self, items, k):
        items = list(items)
        return self.rng.sample(items, min(k, len(items)))


def line_mutations(c, s):
    """Deleted, duplicated and structural lines."""
    for i, sec, name, _ in c.pick(s.sets, 2):
        c.add("deleted line", s, s.text(s.lines[:i] + s.lines[i + 1:]), "either", [name])
    for i, kind in c.pick(s.structure, 1):
        # A missing `subsection` or `end` unbalances the file.
        c.add("deleted subsection/end", s, s.text(s.lines[:i] + s.lines[i + 1:]), "fail",
              ["Line <", "subsection"])
    for i, sec, name, _ in c.pick(s.sets, 1):
        c.add("duplicated line", s, s.text(s.lines[:i + 1] + s.lines[i:]), "either", [name])
    for i, kind in c.pick(s.structure, 1):
        c.add("duplicated subsection/end", s, s.text(s.lines[:i + 1] + s.lines[i:]), "fail",
              ["Line <", "subsection"])


def value_mutations(c, s):
    """Wrong types, NaN, infinities, trailing garbage, binary values."""
    settable = [x for x in s.sets if x[2] not in FREE_TEXT]
    for _, sec, name, value in c.pick(settable, 3):
        wrong = c.rng.choice(["not-a-value", "1.5.7", "yes please", "[1, 2]", "0x1G"])
        c.add("wrong type", s, s.with_value(sec, name, wrong), "fail", [name])
    numbers = [x for x in settable if numeric(x[3])]
    for _, sec, name, value in c.pick(numbers, 3):
        parts = [p.strip() for p in value.split(",")]
        parts[c.rng.randrange(len(parts))] = c.rng.choice(["nan", "NaN", "-nan"])
        c.add("nan", s, s.with_value(sec, name, ", ".join(parts)), "fail", [name])
    for _, sec, name, value in c.pick(numbers, 3):
        parts = [p.strip() for p in value.split(",")]
        parts[c.rng.randrange(len(parts))] = c.rng.choice(["inf", "-inf", "1e999", "-1e400", "infinity"])
        c.add("inf", s, s.with_value(sec, name, ", ".join(parts)), "fail", [name])
    for _, sec, name, value in c.pick(numbers, 1):
        c.add("trailing garbage", s, s.with_value(sec, name, value + "abc"), "fail", [name])
    for i, sec, name, value in c.pick(settable, 1):
        garbage = "".join(chr(c.rng.choice([0, 1, 7, 27, 127])) for _ in range(4))
        c.add("binary value", s, s.with_value(sec, name, value + garbage), "fail", [name, f"Line <{i + 1}>"])


def size_mutations(c, s):
    """Negative and zero sizes, out-of-range factors, huge counts."""
    d = s.dim
    cases = [("Time", "Time step", "-1e-6"), ("Time", "Time step", "0"),
             ("Time", "Minimum time step", "0"), ("Time", "Minimum time step", "2"),
             ("Time", "Number of steps", "-3"), ("Time", "Easy step iterations", "0"),
             ("Physics", "Thickness", "0"), ("Physics", "Thickness", "-1e-3"),
             ("Physics", "Temperature", "-20"),
             ("Output", "Output interval", "-1"),
             ("Thermal", "Heat capacity", "0"), ("Thermal", "Conductivity", "-14"),
             ("Thermal", "Taylor-Quinney coefficient", "1.5"), ("Thermal", "Initial temperature", "0"),
             ("Thermal", "Max Newton iterations", "0"), ("Solver", "Max Newton iterations", "0"),
             ("Solver", "Residual tolerance", "-1"), ("Solver", "Threads", "-2"),
             ("Geometry", "Jitter", "0.5"), ("Geometry", "Jitter", "-0.1"),
             ("Geometry", "Grading", ", ".join(["0.5"] * d)),
             ("Remeshing", "Interval", "-1"), ("Remeshing", "Free surface id", "300")]
    if s.box:
        cases += [("Geometry", "Subdivisions", ", ".join(["0"] + ["4"] * (d - 1))),
                  ("Geometry", "Subdivisions", ", ".join(["-4"] + ["4"] * (d - 1)))]
    if s.tool:
        cases += [("Tool", "Edge radius", "0"), ("Tool", "Edge radius", "-1e-4"),
                  ("Tool", "Flank length", "-2e-4"), ("Tool", "Rake angle", "95"),
                  ("Tool", "Clearance angle", "-5"), ("Tool", "Outline length", "0"),
                  ("Tool", "Rake angle", "60"),  # with clearance >= 30: no wedge
                  ("Contact", "Penalty", "-1e16"), ("Contact", "Penalty", "0"),
                  ("Contact", "Friction coefficient", "-0.3"),
                  ("Contact", "Regularization velocity", "0")]
    if s.remeshing:
        cases += [("Remeshing", "Alpha", "0.5"), ("Remeshing", "Alpha", "1000"),
                  ("Remeshing", "Critical length factor", "-0.1"), ("Remeshing", "Sliver factor", "0.9"),
                  ("Remeshing", "Maximum volume loss fraction", "0"),
                  ("Remeshing", "Obstacle depth factor", "0")]
    model = s.values.get("Constitutive model/Model name", "J2 plasticity")
    cases += [(f"Constitutive model/{model}", "Young modulus", "0"),
              (f"Constitutive model/{model}", "Young modulus", "-2e11"),
              (f"Constitutive model/{model}", "Poisson ratio", "0.7"),
              (f"Constitutive model/{model}", "Poisson ratio", "-1.5")]
    for sec, name, value in c.pick(cases, 5):
        if name == "Rake angle" and value == "60":
            text = s.with_value(sec, name, value)
            c.add("negative/zero size", s, Scene(s.path, text).with_value("Tool", "Clearance angle", "35"),
                  "fail", ["Clearance angle", "Rake angle"])
            continue
        c.add("negative/zero size", s, s.with_value(sec, name, value), "fail", [name])
    huge = [("Time", "Number of steps", "99999999999"), ("Solver", "Max Newton iterations", "1e20"),
            ("Output", "Output interval", "4294967296")]
    if s.box:
        huge += [("Geometry", "Subdivisions", ", ".join(["100000"] * d)),
                 ("Geometry", "Subdivisions", ", ".join(["4294967295"] * d)),
                 ("Geometry", "Subdivisions", ", ".join(["2147483647"] + ["1"] * (d - 1))),
                 ("Geometry", "Subdivisions", ", ".join(["4000", "4000", "40"][:d] if d == 3 else ["6000", "6000"]))]
    else:
        huge += [("Geometry", "Subdivisions", "30000, 30000")]
    for sec, name, value in c.pick(huge, 2):
        c.add("huge count", s, s.with_value(sec, name, value), "fail", [name])
        # The runner's zero-step override would replace the mutated value.
        c.cases[-1]["keep_steps"] = name == "Number of steps"


def section_mutations(c, s):
    """Unknown sections and parameters, misplaced and malformed statements."""
    tops = [i for i, kind in s.structure if kind == "subsection" and not s.lines[i].startswith(" ")]
    where = c.rng.choice(tops) if tops else len(s.lines)
    block = ["subsection Bogus section", "  set Speed = 1", "end"]
    c.add("unknown section", s, s.text(s.lines[:where] + block + s.lines[where:]), "fail", ["Bogus section"])
    inner = [i for i, kind in s.structure if kind == "subsection"]
    i = c.rng.choice(inner)
    c.add("unknown section", s, s.text(s.lines[:i + 1] + ["subsection Nested bogus", "end"] + s.lines[i + 1:]),
          "fail", ["Nested bogus"])
    for i, sec, name, _ in c.pick(s.sets, 1):
        c.add("unknown parameter", s, s.text(s.lines[:i] + ["  set Bogus parameter = 1"] + s.lines[i:]),
              "fail", ["Bogus parameter"])
    i, sec, name, value = c.rng.choice(s.sets)
    lines = list(s.lines)
    lines[i] = f"set {name} {value}"
    c.add("malformed statement", s, s.text(lines), "fail", [f"Line <{i + 1}>"])
    c.add("malformed statement", s, s.text(s.lines + ["end", ""]), "fail", ["Line <", "subsection"])
    c.add("malformed statement", s, s.text(s.lines + ["subsection Time", ""]), "fail", ["subsection"])
    c.add("include", s, s.text(["include no/such/file.prm"] + s.lines), "fail", ["Line <1>"])


def file_mutations(c, s):
    """Truncated files, binary lines, CRLF, a byte-order mark, a long value."""
    data = s.text()
    for _ in range(2):
        cut = c.rng.randrange(1, len(data))
        head = data[:cut]
        depth = sum(1 for l in head.split("\n") if l.strip().startswith("subsection ")) - \
            sum(1 for l in head.split("\n") if l.strip() == "end")
        c.add("truncated", s, head, "fail" if depth > 0 else "either", ["subsection", "Line <"])
    for _ in range(1):
        at = c.rng.randrange(len(s.lines))
        raw = bytes(c.rng.choice([b for b in range(256) if b not in (10, 13, 35, 32, 9)]) for _ in range(24))
        c.add("binary line", s, None, "fail", [f"Line <{at + 1}>"],
              binary=(s.text(s.lines[:at]) + ("\n" if at else "")).encode() + raw + b"\n" +
              s.text(s.lines[at:]).encode())
    c.add("crlf", s, data.replace("\n", "\r\n"), "either", ["Line <"])
    c.add("byte-order mark", s, "\ufeff" + data, "either", ["Line <1>"])
    _, sec, name, _ = c.rng.choice([x for x in s.sets if x[2] not in FREE_TEXT])
    c.add("long value", s, s.with_value(sec, name, "9" * 100000), "fail", [name])


def scene_mutations(c, s):
    """Contradictions between parameters: geometry, tool, boundary ids."""
    d = s.dim
    other = 3 if d == 2 else 2
    c.add("wrong dimension", s, s.with_value("", "Dimension", str(other)), "fail",
          ["Subdivisions", "Lower corner", "Upper corner", "Shape", "Fixed", "Velocity", "Point", "Traction",
           "Body force", "Grading", "Cluster point"])
    if s.box:
        lo = [float(v) for v in s.values.get("Geometry/Lower corner", "0, 0").split(",")]
        hi = [float(v) for v in s.values.get("Geometry/Upper corner", "3.7e-3, 1.8e-3").split(",")]
        for axis in range(d):
            flat = list(hi)
            flat[axis] = lo[axis]
            c.add("zero-extent box", s, s.with_value("Geometry", "Upper corner", ", ".join(map(repr, flat))),
                  "fail", ["Upper corner"])
        c.add("inverted box", s, s.with_value("Geometry", "Upper corner", ", ".join(repr(-v) for v in hi)),
              "fail", ["Upper corner"])
        c.add("wrong count", s, s.with_value("Geometry", "Lower corner", "0"), "fail", ["Lower corner"])
        c.add("wrong count", s, s.with_value("Geometry", "Subdivisions", ", ".join(["3"] * (d + 1))), "fail",
              ["Subdivisions"])
        if s.tool:
            mid = [0.5 * (a + b) for a, b in zip(lo, hi)]
            c.add("tool inside the block", s, s.with_value("Tool", "Tip position", f"{mid[0]!r}, {mid[1]!r}"),
                  "fail", ["Tool"])
            c.add("tool inside the block", s,
                  s.with_value("Tool", "Tip position", f"{mid[0]!r}, {lo[1] - 1e-3!r}"), "fail", ["Tool"])
            c.add("tool inside the block", s,
                  s.with_value("Tool", "Tip position", f"{hi[0]!r}, {0.5 * (lo[1] + hi[1])!r}"), "fail", ["Tool"])
    if s.tool:
        c.add("wrong count", s, s.with_value("Tool", "Velocity", "-1, 0, 0, 0"), "fail", ["Velocity"])
        # A tool at rest is allowed (static contact, tests).
        c.add("tool at rest", s, s.with_value("Tool", "Velocity", ", ".join(["0"] * 2)), "either", ["Velocity"])
        if d == 3:
            c.add("contradicting values", s, s.with_value("Tool", "Velocity", "-1, 0, 0.5"), "fail", ["Velocity"])
    comps = "xyz"[:d]
    fixed = s.values.get("Boundary conditions/Fixed", "2: xy")
    ids = [int(e.split(":")[0]) for e in fixed.split(";") if ":" in e]
    first = ids[0]
    bc = "Boundary conditions"
    c.add("contradicting boundary ids", s, s.with_value(bc, "Fixed", f"{first}: {comps}; {first}: x"), "fail",
          ["Fixed"])
    c.add("contradicting boundary ids", s,
          s.with_value(bc, "Velocity", f"{first}: y = " + " ".join(["0"] * d)), "fail", ["Velocity"])
    c.add("contradicting boundary ids", s, s.with_value(bc, "Traction", "1: " + " ".join(["1e6"] * d) +
                                                         "; 1: " + " ".join(["0"] * d)), "fail", ["Traction"])
    c.add("missing boundary id", s, s.with_value(bc, "Fixed", fixed + f"; 77: {comps}"), "fail", ["Fixed"])
    c.add("missing boundary id", s, s.with_value(bc, "Reaction boundaries", "42"), "fail", ["Reaction boundaries"])
    c.add("bad boundary entry", s, s.with_value(bc, "Fixed", f"-1: {comps}"), "fail", ["Fixed"])
    c.add("bad boundary entry", s, s.with_value(bc, "Fixed", f"{first}: w"), "fail", ["Fixed"])
    c.add("bad boundary entry", s, s.with_value(bc, "Velocity", f"{first}: y = 1"), "fail", ["Velocity"])
    c.add("bad boundary entry", s, s.with_value(bc, "Body force", "1e3"), "fail", ["Body force"])
    th = s.text() if s.thermal else s.with_value("Thermal", "Enabled", "true")
    ts = Scene(s.path, th)
    c.add("contradicting boundary ids", s,
          Scene(s.path, ts.with_value("Thermal", "Prescribed temperature", f"{first}: 300")).with_value(
              "Thermal", "Convection", f"{first}: 10, 293"), "fail", ["Prescribed temperature"])
    c.add("contradicting boundary ids", s, ts.with_value("Thermal", "Prescribed flux", f"{first}: 1; {first}: 2"),
          "fail", ["Prescribed flux"])
    c.add("missing boundary id", s, ts.with_value("Thermal", "Convection", "88: 10, 293"), "fail", ["Convection"])
    c.add("unknown selection", s, s.with_value("Geometry", "Shape", "sphere"), "fail", ["Shape"])
    c.add("unknown selection", s, s.with_value("Constitutive model", "Model name", "granite"), "fail", ["Model name"])
    c.add("unknown selection", s, s.with_value("Physics", "Rigid tool", "maybe"), "fail", ["Rigid tool"])
    for value in [c.rng.choice(["/dev/null/out", "/proc/pfem_fuzz/out"])]:
        c.add("unwritable output", s, s.with_value("Output", "Output directory", value), "fail",
              ["Output directory"])
        c.cases[-1]["keep_output"] = value


def whole_file_cases(c):
    c.add("empty file", None, "", "fail", ["parameter file"])
    c.add("empty file", None, "\n\n   \n", "fail", ["parameter file"])
    c.add("empty file", None, "# only a comment\n", "fail", ["parameter file"])
    c.add("binary line", None, None, "fail", ["Line <1>"], binary=bytes(range(256)))
    nested = ["subsection Deep"] * 200 + ["end"] * 200
    c.add("unknown section", None, "\n".join(nested) + "\n", "fail", ["Deep"])


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out")
    ap.add_argument("--source", default=os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
    ap.add_argument("--seed", type=int, default=20240517)
    args = ap.parse_args()
    c = Corpus(args.seed)
    for path in BASE_FILES:
        with open(os.path.join(args.source, path), encoding="utf-8") as f:
            s = Scene(path, f.read())
        for mutate in (line_mutations, value_mutations, size_mutations, section_mutations, file_mutations,
                       scene_mutations):
            mutate(c, s)
    whole_file_cases(c)
    os.makedirs(args.out, exist_ok=True)
    manifest = []
    for k, case in enumerate(c.cases):
        slug = re.sub(r"[^a-z0-9]+", "_", case["category"]).strip("_")
        name = f"{k:04d}_{slug}.prm"
        with open(os.path.join(args.out, name), "wb") as f:
            f.write(case["binary"] if case["binary"] is not None else case["text"].encode("utf-8"))
        entry = {k2: v for k2, v in case.items() if k2 not in ("text", "binary")}
        entry["file"] = name
        manifest.append(entry)
    with open(os.path.join(args.out, "manifest.json"), "w") as f:
        json.dump(manifest, f, indent=1)
    counts = {}
    for m in manifest:
        counts[m["category"]] = counts.get(m["category"], 0) + 1
    print(f"{len(manifest)} cases in {args.out}: " + ", ".join(f"{k} {v}" for k, v in sorted(counts.items())))


if __name__ == "__main__":
    main()
