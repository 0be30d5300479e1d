// The tool-aware α-shape (Remesher::set_obstacle, doc/pfem.md): a block with
// a circular groove whose surface particles are sparse (3h apart along the
// arc, h inside), as at a large tool edge radius where the material piles
// up. Without the obstacle, the α-shape keeps chords between the arc
// particles and the flat caps below them, which reach ≈ 0.28 h into the
// groove (the tool); with the groove's disk as the obstacle, no kept simplex
// reaches deeper than `Obstacle depth factor` × its h (checked at centroids
// and edge midpoints with the nominal spacing), the arc particles stay on the
// boundary, and an obstacle far from the body changes nothing. A cloud whose
// previous cells the tool ploughed into keeps their area outside the groove
// (Keep material at obstacle), unless its chords turn the tool's normal by
// more than Maximum chord turn (they span a tool edge).
#include <pfem_cut/pfem/remesher.h>

#include <cmath>
#include <cstdio>

using namespace pfem_cut;

namespace
{
  int failures = 0;

  void
  check(bool ok, const std::string &what, double value, double reference)
  {
    std::printf("%-64s %s value %.6g ref %.6g\n", what.c_str(), ok ? "ok  " : "FAIL", value, reference);
    if (!ok)
      ++failures;
  }

  const double   h = 0.05, R = 0.2, pi = 3.14159265358979323846;
  const Point<2> centre(0.5, 0.5);

  double
  disk_distance(const Point<2> &x)
  {
    return x.distance(centre) - R;
  }

  /// Deepest point (centroid or edge midpoint) of any cell inside the disk.
  double
  deepest(const SimplexMesh<2> &mesh)
  {
    double d = 0;
    for (const auto &c : mesh.cells)
      {
        Point<2> g;
        for (const unsigned int v : c)
          g += mesh.vertices[v] / 3.0;
        d = std::max(d, -disk_distance(g));
        for (unsigned int a = 0; a < 3; ++a)
          d = std::max(d, -disk_distance(0.5 * (mesh.vertices[c[a]] + mesh.vertices[c[(a + 1) % 3]])));
      }
    return d;
  }
  /// The block [0,1] × [0,0.5] on a grid of spacing h minus the disk (with a
  /// margin of h/2), plus particles on the lower half of the arc every
  /// `arc_spacing` h (their indices in `arc`); one field "f".
  ParticleCloud<2>
  grooved_block(double arc_spacing, std::vector<unsigned int> &arc)
  {
    ParticleCloud<2>      cloud(std::vector<std::string>{"f"});
    std::vector<Point<2>> x;
    for (unsigned int j = 0; j <= 10; ++j)
      for (unsigned int i = 0; i <= 20; ++i)
        {
          const Point<2> p(i * h, j * h);
          if (disk_distance(p) > 0.5 * h)
            x.push_back(p);
        }
    const unsigned int n_arc = std::lround(pi * R / (arc_spacing * h));
    arc.clear();
    for (unsigned int k = 0; k <= n_arc; ++k)
      {
        const double phi = pi + pi * k / n_arc;
        arc.push_back(x.size());
        x.push_back(centre + R * Point<2>(std::cos(phi), std::sin(phi)));
      }
    cloud.resize(x.size());
    cloud.positions = x;
    return cloud;
  }
} // namespace

int
main()
{
  // Block [0,1] × [0,0.5] on a grid of spacing h, minus the disk (with a
  // margin of h/2), plus particles on the arc every 3h.
  std::vector<unsigned int> arc;
  const ParticleCloud<2>    cloud = grooved_block(3, arc);

  RemeshParameters prm;
  const double     area = 0; // no measure check: the areas are compared below
  double           area_plain = 0;
  {
    const Remesher<2>       plain(prm);
    const RemeshResult<2>   r = plain.remesh(cloud, area);
    const double            d = deepest(r.mesh);
    check(r.report.success && d > 0.2 * h, "without obstacle: chords reach into the groove (depth/h > 0.2)", d / h,
          0.2);
    area_plain = r.mesh.total_measure();
  }
  {
    Remesher<2> aware(prm);
    aware.set_obstacle(disk_distance);
    const RemeshResult<2> r = aware.remesh(cloud, area);
    const double          d = deepest(r.mesh);
    check(r.report.success, "with obstacle: remesh succeeds", r.report.success, 1);
    check(d <= prm.obstacle_depth_factor * h * 1.5, "with obstacle: depth/h <= 1.5 x Obstacle depth factor", d / h,
          1.5 * prm.obstacle_depth_factor);
    check(r.report.obstacle_removed_cells > 0, "with obstacle: cells removed as inside the obstacle",
          r.report.obstacle_removed_cells, 1);
    // Every arc particle survives and lies on the boundary.
    std::vector<char> on_boundary(r.mesh.vertices.size(), 0);
    for (const auto &f : r.mesh.boundary_faces)
      for (const unsigned int v : f.vertices)
        on_boundary[v] = 1;
    unsigned int arc_on_boundary = 0;
    for (unsigned int k = 0; k < r.source.size(); ++k)
      for (const unsigned int a : arc)
        if (r.source[k] == a && on_boundary[k])
          ++arc_on_boundary;
    check(arc_on_boundary == arc.size(), "with obstacle: arc particles on the boundary", arc_on_boundary, arc.size());
    // Nothing of the body outside the groove goes: the area is that of the
    // block minus the half disk, less the gaps between the sparse arc
    // particles (3h apart) and the grid particles behind them, from which
    // the chords are now cut (measured 0.969), and less than without.
    const double exact = 0.5 - 0.5 * pi * R * R;
    const double a     = r.mesh.total_measure();
    check(a <= exact * (1 + 1e-12) && a >= 0.95 * exact && a < area_plain,
          "with obstacle: area / (block - half disk) in [0.95, 1]", a / exact, 1);
  }
  {
    // An obstacle far away: bit-identical mesh.
    const Remesher<2> plain(prm);
    Remesher<2>       far(prm);
    far.set_obstacle([](const Point<2> &p) { return 10.0 - p[0]; }); // x > 10 is inside
    const RemeshResult<2> a = plain.remesh(cloud, area), b = far.remesh(cloud, area);
    bool same = a.mesh.cells.size() == b.mesh.cells.size();
    for (unsigned int c = 0; same && c < a.mesh.cells.size(); ++c)
      same = a.mesh.cells[c] == b.mesh.cells[c];
    check(same, "far obstacle: identical cells", b.mesh.cells.size(), a.mesh.cells.size());
  }
  for (const auto rule : {RemeshParameters::InsertionRule::centroid, RemeshParameters::InsertionRule::longest_edge})
    {
      // Arc particles every h, so that the α-shape keeps the chords between
      // them (0.03 h deep), and refinement everywhere (plastic power 1 in
      // every cell against TOL 1e-9): the new surface particle between two
      // arc particles would sit on their chord, 0.03 h inside the groove
      // (ten times the penetration a contact penalty holds); it goes onto
      // the arc.
      RemeshParameters refining = prm;
      refining.adaptive_refinement  = true;
      refining.refinement_tolerance = 1e-9;
      refining.insertion_rule       = rule;
      std::vector<unsigned int> dense_arc;
      ParticleCloud<2>          powered = grooved_block(1, dense_arc);
      std::fill(powered.values.begin(), powered.values.end(), 1.0);
      Remesher<2> aware(refining);
      aware.set_obstacle(disk_distance);
      const RemeshResult<2> r = aware.remesh(powered, area, 0, 0);
      double deepest_vertex = 0;
      for (const Point<2> &v : r.mesh.vertices)
        deepest_vertex = std::max(deepest_vertex, -disk_distance(v));
      const std::string name = rule == RemeshParameters::InsertionRule::centroid ? "centroid" : "longest edge";
      check(r.report.success && r.report.inserted > 0, "refined (" + name + "): particles inserted",
            r.report.inserted, 1);
      check(deepest_vertex < 1e-9 * R, "refined (" + name + "): no particle inside the groove (depth/R < 1e-9)",
            deepest_vertex / R, 0);
    }
  {
    // The tool ploughed into previous cells: the cloud comes from the plain
    // mesh, whose chords between the sparse arc particles (3h apart) reach
    // 0.28 h into the groove. Cutting those cells away with their area
    // (Keep material at obstacle = false) loses the material between the
    // chords and the grid (3% of the area, measured above); with the rule
    // their deep chords get particles on the arc (projected along the
    // finite-difference gradient of the distance: to 1e-8 R here) and the
    // body keeps what lies outside the groove.
    ParticleCloud<2> ploughed = cloud;
    {
      const Remesher<2>     plain(prm);
      const RemeshResult<2> r = plain.remesh(cloud, area);
      for (const auto &c : r.mesh.cells)
        for (const unsigned int v : c)
          ploughed.previous_cells.push_back(r.source[v]);
    }
    const double exact = 0.5 - 0.5 * pi * R * R;
    RemeshParameters cutting = prm;
    cutting.keep_material_at_obstacle = false;
    Remesher<2> cut(cutting);
    cut.set_obstacle(disk_distance);
    const RemeshResult<2> lost = cut.remesh(ploughed, area);
    // The chords between the arc particles (π/4 of arc apart) turn the
    // disk's normal by 45°: a limit of 60° cuts them.
    RemeshParameters keeping_parameters = prm;
    keeping_parameters.keep_material_at_obstacle = true;
    keeping_parameters.max_chord_turn            = pi / 3;
    Remesher<2> keeping(keeping_parameters);
    keeping.set_obstacle(disk_distance);
    const RemeshResult<2> kept = keeping.remesh(ploughed, area);
    const double          a_lost = lost.mesh.total_measure() / exact, a_kept = kept.mesh.total_measure() / exact;
    check(lost.report.success && a_lost < 0.98, "ploughed, cells cut: area / (block - half disk) < 0.98", a_lost,
          0.98);
    check(kept.report.success && std::abs(a_kept - 1) < 0.005,
          "ploughed, material kept: |area / (block - half disk) - 1| < 0.005", a_kept, 1);
    double       farthest_new = 0;
    unsigned int n_new        = 0;
    for (unsigned int k = 0; k < kept.source.size(); ++k)
      if (kept.source[k] >= cloud.size())
        {
          ++n_new;
          farthest_new = std::max(farthest_new, std::abs(disk_distance(kept.mesh.vertices[k])));
        }
    check(n_new > 0 && n_new == kept.report.inserted_preserving, "ploughed, material kept: particles inserted",
          n_new, kept.report.inserted_preserving);
    check(farthest_new < 1e-6 * R, "ploughed, material kept: new particles on the arc (|distance|/R < 1e-6)",
          farthest_new / R, 0);
    check(deepest(kept.mesh) <= prm.obstacle_depth_factor * h * 1.5,
          "ploughed, material kept: depth/h <= 1.5 x Obstacle depth factor", deepest(kept.mesh) / h,
          1.5 * prm.obstacle_depth_factor);
    // A limit of 30°: the same chords now span the "edge" (as a chord
    // across a sharp tool edge does, where chip and machined surface part):
    // no particle goes onto them, and the cells go as without the rule.
    keeping_parameters.max_chord_turn = pi / 6;
    Remesher<2> edge_spanning(keeping_parameters);
    edge_spanning.set_obstacle(disk_distance);
    const RemeshResult<2> spanned = edge_spanning.remesh(ploughed, area);
    check(spanned.report.success && spanned.report.inserted_preserving == 0,
          "ploughed, chords turn more than Maximum chord turn: nothing inserted",
          spanned.report.inserted_preserving, 0);
    check(spanned.mesh.total_measure() == lost.mesh.total_measure(),
          "ploughed, chords turn more than Maximum chord turn: area as cut", spanned.mesh.total_measure() / exact,
          a_lost);
  }
  std::printf(failures ? "%d FAILED\n" : "all passed\n", failures);
  return failures ? 1 : 0;
}
