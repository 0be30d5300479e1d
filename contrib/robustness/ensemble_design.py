"""The members of the robustness ensemble and the --set overrides of each.

Geometry of the scenes (prm/cut2d.prm, prm/cut3d.prm): a 3.7 mm x 1.8 mm
block (3D: 0.3 mm thick), the tool moving in -x.  Tool/Tip position is the
lowest point of the edge arc; the depth of cut is 1.8 mm - its y.  The tool
starts with its front (its leftmost point below the block's top)
FRONT_CLEARANCE clear of the block's face x = 3.7 mm, as in prm/cut2d.prm.
"""

import math

BLOCK_X = 3.7  # mm
BLOCK_Y = 1.8  # mm
BLOCK_Z_3D = 0.3  # mm, prm/cut3d.prm
FRONT_CLEARANCE = 0.010  # mm
JITTER = 0.1
# The tool of prm/cut2d.prm (Section 5.1 of the paper): edge radius [mm],
# rake [degrees, as Tool/Rake angle expects], depth [mm], Coulomb friction.
PAPER_TOOL = dict(edge_radius=0.4, rake=0.0, depth=0.6, friction=0.0)

# Planning: CPU seconds of a 500-step run of prm/cut2d.prm with refinement
# off and on (measured: full runs at 0.2-0.1 mm and 0.05 mm off, 100-step
# runs extrapolated otherwise), and of a run of prm/cut3d.prm's lattice.  Used to
# order the runs (longest first) and by --list.
CPU_2D = {False: {0.2: 6.0, 0.15: 11.0, 0.1: 28.0, 0.075: 65.0, 0.05: 190.0},
          True: {0.2: 18.0, 0.15: 30.0, 0.1: 65.0, 0.075: 120.0, 0.05: 300.0}}
CPU_3D = 200.0


def subdivisions(h, dim=2):
    """Cells per axis for the spacing h [mm] (contrib/bench_cut.py)."""
    cells = [max(1, round(BLOCK_X / h)), max(1, round(BLOCK_Y / h))]
    if dim == 3:
        cells.append(max(1, round(BLOCK_Z_3D / h)))
    return cells


def tool_front_offset(edge_radius, rake_deg, depth):
    """x of the tool's front (its leftmost point at or below the block's top)
    minus the tip's x [mm], for a 0-degree clearance.  The edge arc's outward
    normals run from -90 degrees (the tip) to -180 - rake degrees, where the
    rake face starts and rises along (sin rake, cos rake) (RigidTool)."""
    r, g = edge_radius, math.radians(rake_deg)
    centre_y = BLOCK_Y - depth + r
    candidates = []
    n = 2000
    for i in range(n + 1):
        theta = -0.5 * math.pi + (-0.5 * math.pi - g) * i / n
        if centre_y + r * math.sin(theta) <= BLOCK_Y:
            candidates.append(r * math.cos(theta))
    start_x, start_y = r * math.cos(-math.pi - g), centre_y + r * math.sin(-math.pi - g)
    if start_y < BLOCK_Y:
        candidates.append(start_x + (BLOCK_Y - start_y) * math.tan(g))
    return min(candidates)


def tip_position(edge_radius, rake_deg, depth):
    """Tool/Tip position [mm] (x, y): the front FRONT_CLEARANCE clear of x = 3.7 mm."""
    x = BLOCK_X + FRONT_CLEARANCE - tool_front_offset(edge_radius, rake_deg, depth)
    return x, BLOCK_Y - depth


class Run:
    """One member of the ensemble."""

    def __init__(self, category, h, seed, refine, tool=None, scene="cut2d.prm", steps=None, as_shipped=False):
        self.category = category
        # as_shipped: the scene file's own lattice and refinement settings
        # (h is then only its nominal spacing); only the jitter seed is set.
        self.as_shipped = as_shipped
        self.scene = scene
        self.dim = 3 if scene.startswith("cut3d") else 2
        self.h = h
        self.seed = seed
        self.refine = refine
        self.tool = dict(PAPER_TOOL, **(tool or {}))
        self.steps = steps
        self.name = self.make_name()

    def make_name(self):
        t = self.tool
        return "%dd_h%.3f_s%d_%s_r%.2f_g%+g_d%.1f_mu%.1f" % (
            self.dim, self.h, self.seed, "ref" if self.refine else "uni", t["edge_radius"], t["rake"],
            t["depth"], t["friction"])

    def as_dict(self):
        return dict(name=self.name, category=self.category, scene=self.scene, dim=self.dim, h=self.h,
                    seed=self.seed, refine=self.refine, steps=self.steps, **self.tool)

    def geometry_overrides(self):
        sets = [] if self.as_shipped else \
            ["Geometry/Subdivisions=%s" % ", ".join(str(c) for c in subdivisions(self.h, self.dim))]
        sets += ["Geometry/Jitter=%g" % (JITTER if self.seed > 0 else 0.0), "Geometry/Jitter seed=%d" % self.seed]
        return sets

    def tool_overrides(self):
        t = self.tool
        x, y = tip_position(t["edge_radius"], t["rake"], t["depth"])
        tip = "%.6ge-3, %.6ge-3" % (x, y) + (", 0" if self.dim == 3 else "")
        return ["Tool/Edge radius=%ge-3" % t["edge_radius"], "Tool/Rake angle=%g" % t["rake"],
                "Tool/Tip position=%s" % tip, "Contact/Friction coefficient=%g" % t["friction"]]

    def refinement_overrides(self, args):
        if self.as_shipped:
            return []
        if not self.refine:
            return ["Remeshing/Adaptive refinement=false"]
        tol = args.refinement_tolerance * (self.h * 1e-3 if self.dim == 3 else 1.0)
        return ["Remeshing/Adaptive refinement=true", "Remeshing/Refinement tolerance=%g" % tol,
                "Remeshing/Minimum element size=%ge-3" % (args.min_size_factor * self.h),
                "Remeshing/Maximum element size=%ge-3" % (args.max_size_factor * self.h)]

    def output_overrides(self, args, folder):
        sets = ["Output/Output directory=%s" % folder, "Output/Quiet=true", "Output/Output interval=1000",
                "Output/Write VTU=false", "Output/Write HDF5=false", "Output/Write CSV snapshots=true",
                "Solver/Threads=%d" % args.threads]
        steps = args.steps_override or self.steps
        if steps:
            sets.append("Time/Number of steps=%d" % steps)
        return sets

    def overrides(self, args, folder):
        return (self.geometry_overrides() + self.tool_overrides() + self.refinement_overrides(args) +
                self.output_overrides(args, folder))

    def estimated_cpu_seconds(self):
        if self.dim == 3:
            base = CPU_3D * (2.5 if self.refine else 1.0)
        else:
            base = CPU_2D[self.refine].get(self.h, CPU_2D[self.refine][0.05] * (0.05 / self.h) ** 2.2)
        return base * (self.steps or 500) / 500.0


def spacing_runs():
    """The paper's tool at every spacing, regular and jittered lattices,
    refinement off and on: many seeds where a run is cheap."""
    seeds = {0.2: range(10), 0.15: range(8), 0.1: range(5), 0.075: range(3)}
    runs = [Run("spacing", h, s, refine) for h, ss in seeds.items() for s in ss for refine in (False, True)]
    runs += [Run("spacing", 0.05, 0, False), Run("spacing", 0.05, 0, True)]
    return runs


def tool_factorial_runs():
    """Every combination of edge radius, rake, depth and friction at h = 0.2
    mm with refinement on (one jittered lattice)."""
    return [Run("tool", 0.2, 1, True, dict(edge_radius=r, rake=g, depth=d, friction=mu))
            for r in (0.4, 0.1, 0.02) for g in (-6, 0, 6, 10) for d in (0.3, 0.6) for mu in (0.0, 0.3)]


def tool_sweep_runs():
    """One factor at a time at h = 0.1 mm with refinement on: the edge radius
    (rake 0), the rake of a sharp tool (0.02 mm, as prm/cut2d_rake6.prm),
    then depth and friction."""
    runs = [Run("tool", 0.1, 1, True, dict(edge_radius=r)) for r in (0.2, 0.1, 0.05, 0.02)]
    runs += [Run("tool", 0.1, 1, True, dict(edge_radius=0.02, rake=g)) for g in (-6, 6, 10)]
    runs += [Run("tool", 0.1, 1, True, dict(edge_radius=0.02, rake=6, depth=0.3)),
             Run("tool", 0.1, 1, True, dict(edge_radius=0.02, rake=6, friction=0.3)),
             Run("tool", 0.1, 1, True, dict(friction=0.3))]
    return runs


def contact_runs():
    """The curled chip that lands on the uncut surface: prm/cut2d_rake6.prm
    (rake +6 degrees, 0.02 mm edge, 0.05 mm particles) with a 0.3 mm cut;
    the chip's free end comes down on the top surface near the end of the
    travel and slides on it in self-contact (tests/cut2d_chip_lands.prm is
    the scene with the tip 10 µm further out)."""
    return [Run("contact", 0.05, 0, False, dict(edge_radius=0.02, rake=6, depth=0.3), scene="cut2d_rake6.prm")]


def three_d_runs():
    """prm/cut3d.prm as shipped (its 0.2 mm cloud refined by TOL) and a
    uniform 0.15 mm lattice, each on three jittered lattices."""
    return ([Run("3d", 0.2, s, True, scene="cut3d.prm", as_shipped=True) for s in (1, 2, 3)] +
            [Run("3d", 0.15, s, False, scene="cut3d.prm") for s in (1, 2, 3)])


def full_runs():
    """Every member once (the tool factorial contains a spacing run)."""
    runs, names = [], set()
    for r in spacing_runs() + tool_factorial_runs() + tool_sweep_runs() + contact_runs() + three_d_runs():
        if r.name not in names:
            names.add(r.name)
            runs.append(r)
    return runs


def quick_runs():
    """Six short runs touching every kind of member (for checking the script)."""
    return [Run("spacing", 0.2, 0, False, steps=100),
            Run("spacing", 0.2, 1, True, steps=100),
            Run("tool", 0.15, 2, True, dict(edge_radius=0.02, rake=-6, depth=0.3, friction=0.3), steps=100),
            Run("tool", 0.2, 3, True, dict(edge_radius=0.1, rake=10), steps=100),
            Run("spacing", 0.1, 1, True, steps=60),
            Run("3d", 0.15, 1, False, scene="cut3d.prm", steps=20)]
