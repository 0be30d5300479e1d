// PFEM remesher (Section 3.1, 3.2): conservation on undeformed and strongly
// deformed blocks (2D, 3D), exact α-shape boundaries of non-convex clouds,
// node removal, refinement exactly where P_K > TOL, determinism, bad input.
#include <pfem_cut/base/input_error.h>
#include <pfem_cut/pfem/remesher.h>

#include "pfem_test_utils.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <sstream>

using namespace pfem_cut;

namespace
{
  int failures = 0;

  void
  check(bool ok, const std::string &what, double value, double limit)
  {
    std::printf("%-4s %-70s %.3e (limit %.3e)\n", ok ? "ok" : "FAIL", what.c_str(), value, limit);
    if (!ok)
      ++failures;
  }
  void
  check_equal(long a, long b, const std::string &what)
  {
    std::printf("%-4s %-70s %ld (expected %ld)\n", a == b ? "ok" : "FAIL", what.c_str(), a, b);
    if (a != b)
      ++failures;
  }

  using pfem_test::block;

  template <int dim>
  double
  boundary_measure(const SimplexMesh<dim> &m)
  {
    double s = 0;
    for (const auto &f : m.boundary_faces)
      {
        const auto &a = m.vertices[f.vertices[0]];
        const auto &b = m.vertices[f.vertices[1]];
        if constexpr (dim == 2)
          s += a.distance(b);
        else
          s += 0.5 * cross_product_3d(b - a, m.vertices[f.vertices[2]] - a).norm();
      }
    return s;
  }

  /// Face key → id, for comparing boundary ids before/after.
  template <int dim>
  std::map<std::array<unsigned int, dim>, types::boundary_id>
  face_ids(const SimplexMesh<dim> &m)
  {
    std::map<std::array<unsigned int, dim>, types::boundary_id> ids;
    for (const auto &f : m.boundary_faces)
      {
        auto k = f.vertices;
        std::sort(k.begin(), k.end());
        ids[k] = f.id;
      }
    return ids;
  }

  /// All particles a remesh removed, by the report's counters.
  unsigned int
  removal_total(const RemeshReport &r)
  {
    return r.removed_duplicate + r.removed_short_edge + r.removed_sliver + r.removed_isolated +
           r.removed_coarsening + r.removed_small_body;
  }

  // -------------------------------------------------------------- undeformed
  template <int dim>
  void
  test_undeformed()
  {
    const auto mesh = dim == 2 ? block<dim>({20, 10}, {2.0, 1.0}) : block<dim>({8, 6, 5}, {1.6, 1.2, 1.0});
    const auto cloud = make_particle_cloud(mesh);
    Remesher<dim> remesher{RemeshParameters()};
    const auto r = remesher.remesh(cloud, mesh.total_measure(), 1);
    std::printf("[%dD undeformed] %s\n", dim, r.report.summary().c_str());
    check(r.report.success, std::to_string(dim) + "D undeformed: success", 0, 0);
    check(std::abs(r.report.relative_change) < 1e-12, std::to_string(dim) + "D undeformed: relative measure change",
          std::abs(r.report.relative_change), 1e-12);
    check_equal(r.cloud.size(), cloud.size(), std::to_string(dim) + "D undeformed: particles kept");
    check_equal(r.report.bodies, 1, std::to_string(dim) + "D undeformed: bodies");
    // Boundary faces cover the same surface, and each has the id of the box
    // side it lies on (the Delaunay may split a box face along the other
    // diagonal than the initial mesh did, so compare by geometry).
    check(std::abs(boundary_measure(r.mesh) / boundary_measure(mesh) - 1) < 1e-12,
          std::to_string(dim) + "D undeformed: boundary measure change",
          std::abs(boundary_measure(r.mesh) / boundary_measure(mesh) - 1), 1e-12);
    long wrong = 0;
    for (const auto &f : r.mesh.boundary_faces)
      {
        Point<dim> c;
        for (const unsigned int v : f.vertices)
          c += r.mesh.vertices[v] / double(dim);
        int expected = -1;
        for (unsigned int d = 0; d < dim; ++d)
          {
            const double hi = dim == 2 ? (d == 0 ? 2.0 : 1.0) : (d == 0 ? 1.6 : d == 1 ? 1.2 : 1.0);
            if (std::abs(c[d]) < 1e-12)
              expected = 2 * d;
            else if (std::abs(c[d] - hi) < 1e-12)
              expected = 2 * d + 1;
          }
        wrong += (int(f.id) != expected);
      }
    check_equal(wrong, 0, std::to_string(dim) + "D undeformed: boundary faces with a wrong id");
  }

  // ------------------------------------------------------- side plane (3D)
  /// An interior particle within a sliver's thickness of a box side (as a
  /// particle of the 3D slice drifts onto its plane u_z = 0): the slivers it
  /// makes with the side's particles lie flat on a tagged boundary, and it
  /// goes instead of them (node_removal.cc). Carved instead, they would make
  /// it a boundary particle of that side without the side's tag, i.e. faces
  /// of the free-surface id in the plane and no condition on it.
  void
  test_particle_near_side_plane()
  {
    const auto mesh  = block<3>({6, 4, 3}, {1.2, 0.8, 0.6});
    auto       cloud = make_particle_cloud(mesh);
    const unsigned int n = cloud.size();
    cloud.add_particle(Point<3>(0.5, 0.35, 2e-5), 0);
    Remesher<3> remesher{RemeshParameters()};
    const auto  r = remesher.remesh(cloud, mesh.total_measure(), 1);
    std::printf("[3D near side plane] %s\n", r.report.summary().c_str());
    check(r.report.success, "3D near side plane: success", 0, 0);
    check_equal(r.cloud.size(), n, "3D near side plane: the particle off the plane is removed");
    double side = 0;
    long   free_in_plane = 0;
    for (const auto &f : r.mesh.boundary_faces)
      {
        const auto &a = r.mesh.vertices[f.vertices[0]], &b = r.mesh.vertices[f.vertices[1]],
                   &c = r.mesh.vertices[f.vertices[2]];
        if (std::max({std::abs(a[2]), std::abs(b[2]), std::abs(c[2])}) < 1e-4)
          {
            free_in_plane += (f.id != 4);
            side += 0.5 * cross_product_3d(b - a, c - a).norm();
          }
      }
    check_equal(free_in_plane, 0, "3D near side plane: faces at z = 0 without the side's id 4");
    check(std::abs(side - 0.96) < 1e-12, "3D near side plane: area of the faces at z = 0 - 1.2*0.8",
          std::abs(side - 0.96), 1e-12);
    check(std::abs(r.report.relative_change) < 1e-12, "3D near side plane: volume change",
          std::abs(r.report.relative_change), 1e-12);
  }

  // -------------------------------------------------------------- deformed
  /// Moves the particles of a block step by step (as the mechanics would
  /// move the mesh), remeshes after every step and reports the measure
  /// change of each remesh (measure before = the old mesh, moved).
  template <int dim>
  void
  test_deformed(const std::string &name, unsigned int steps,
                const std::function<void(Point<dim> &)> &motion, double limit = 1e-3)
  {
    auto mesh  = dim == 2 ? block<dim>({40, 20}, {2.0, 1.0}) : block<dim>({12, 8, 6}, {1.5, 1.0, 0.75});
    auto cloud = make_particle_cloud(mesh);
    Remesher<dim> remesher{RemeshParameters()};
    double       worst = 0, total = 0;
    unsigned int removed = 0, n0 = cloud.size(), unbalanced = 0, multi_pass_sliver_removals = 0;
    std::printf("[%dD %s] relative measure change per remesh:", dim, name.c_str());
    for (unsigned int s = 0; s < steps; ++s)
      {
        for (auto &x : cloud.positions)
          motion(x);
        mesh.vertices = cloud.positions;
        double min_m = 1e300;
        for (unsigned int c = 0; c < mesh.cells.size(); ++c)
          min_m = std::min(min_m, mesh.cell_measure(c));
        AssertThrow(min_m > 0, ExcMessage("the test motion inverted a cell"));
        const double before = mesh.total_measure();
        const auto   r      = remesher.remesh(cloud, before, 1);
        std::printf(" %.1e", r.report.relative_change);
        if (!r.report.success || std::abs(r.report.relative_change) > 2e-4)
          std::printf("\n  step %u: %s\n", s, r.report.summary().c_str());
        worst = std::max(worst, std::abs(r.report.relative_change));
        total += r.report.relative_change;
        removed += r.report.particles_in + r.report.inserted - r.report.particles_out;
        unbalanced += r.report.particles_in + r.report.inserted != r.report.particles_out + removal_total(r.report);
        multi_pass_sliver_removals += r.report.quality_iterations > 2 && r.report.removed_sliver > 0;
        cloud = r.cloud;
        mesh  = r.mesh;
      }
    std::printf("\n[%dD %s] %u remeshes: worst |dV/V| per remesh %.3e, sum %.3e, particles removed %u of %u\n", dim,
                name.c_str(), steps, worst, total, removed, n0);
    check(worst < limit, std::to_string(dim) + "D " + name + ": worst measure change per remesh", worst, limit);
    check_equal(count_bodies(mesh), 1, std::to_string(dim) + "D " + name + ": bodies");
    // The removal counters are totals over all quality-control passes.
    std::printf("     %u remeshes removed slivers in 3+ quality passes\n", multi_pass_sliver_removals);
    check_equal(unbalanced, 0,
                std::to_string(dim) + "D " + name + ": remeshes with particles_out != in + inserted - removed");
  }

  template <int dim>
  void
  test_deformed_all()
  {
    // Simple shear with free ends, γ = 2 in 20 steps, plus a non-affine
    // wave: the free ends rotate and stretch by √(1+γ²).
    const unsigned int n_shear = 20;
    test_deformed<dim>("simple shear to gamma 2 + wave", n_shear, [&](Point<dim> &x) {
      x[0] += (2.0 / n_shear) * x[1];
      x[1] += 0.01 * std::sin(1.3 * x[0]) * (1 + x[1]);
    });
    // Upsetting with barrelling: height × e^{-1} (log strain 1) in 20 steps,
    // isochoric, with a parabolic bulge of the sides (friction at the platens).
    const unsigned int n_up = 20;
    const double       f    = std::exp(-1.0 / n_up);
    test_deformed<dim>("upsetting to log strain 1, barrelling", n_up, [&](Point<dim> &x) {
      const double y = x[1], bulge = 1 + 0.15 * (1 - f) * 4 * y * (1 - y);
      x[1] *= f;
      if constexpr (dim == 2)
        x[0] = (x[0] - 1.0) / f * bulge + 1.0;
      else
        {
          x[0] = (x[0] - 0.75) / std::sqrt(f) * bulge + 0.75;
          x[2] = (x[2] - 0.375) / std::sqrt(f) * bulge + 0.375;
        }
    });
  }

  // -------------------------------------------------------------- α-shape
  template <int dim>
  ParticleCloud<dim>
  grid_cloud(const std::function<bool(const Point<dim> &)> &inside, const std::array<int, dim> &n, double d)
  {
    ParticleCloud<dim> c;
    if constexpr (dim == 2)
      {
        for (int j = 0; j <= n[1]; ++j)
          for (int i = 0; i <= n[0]; ++i)
            if (inside(Point<2>(i * d, j * d)))
              c.add_particle(Point<2>(i * d, j * d), 0);
      }
    else
      for (int k = 0; k <= n[2]; ++k)
        for (int j = 0; j <= n[1]; ++j)
          for (int i = 0; i <= n[0]; ++i)
            if (inside(Point<3>(i * d, j * d, k * d)))
              c.add_particle(Point<3>(i * d, j * d, k * d), 0);
    return c;
  }

  /// α-shape of `cloud`: at α = 0.9 it must be exact; at the default α it
  /// may keep up to `extra_measure` more (at most three fill half-cells per
  /// re-entrant corner, see doc/pfem.md), but must find the same bodies.
  template <int dim>
  void
  check_shape(const std::string &name, const ParticleCloud<dim> &cloud, double area, double perimeter,
              unsigned int bodies, double extra_measure)
  {
    RemeshParameters prm;
    prm.alpha    = 0.9;
    const auto r = Remesher<dim>(prm).remesh(cloud, area, 0);
    std::printf("[%s, alpha 0.9] %s\n", name.c_str(), r.report.summary().c_str());
    check(std::abs(r.report.measure_after - area) < 1e-12 * area, name + ", alpha 0.9: measure error",
          std::abs(r.report.measure_after - area), 1e-12 * area);
    const double p = boundary_measure(r.mesh);
    check(std::abs(p - perimeter) < 1e-12 * perimeter, name + ", alpha 0.9: boundary measure error",
          std::abs(p - perimeter), 1e-12 * perimeter);
    check_equal(r.report.bodies, bodies, name + ", alpha 0.9: bodies");
    check_equal(r.cloud.size(), cloud.size(), name + ", alpha 0.9: particles kept");

    const auto rd = Remesher<dim>(RemeshParameters()).remesh(cloud, area, 0);
    std::printf("[%s, default alpha %.2f] %s\n", name.c_str(), RemeshParameters().alpha, rd.report.summary().c_str());
    const double excess = rd.report.measure_after - area;
    check(excess > -1e-12 * area && excess < extra_measure + 1e-12 * area,
          name + ", default alpha: measure excess (corner fill)", excess, extra_measure);
    check_equal(rd.report.bodies, bodies, name + ", default alpha: bodies");
  }

  void
  test_alpha_shapes()
  {
    const double d = 0.1;
    auto in = [](double a, double lo, double hi) { return a > lo - 1e-9 && a < hi + 1e-9; };
    // At a re-entrant right-angle corner of a grid-sampled cloud, the
    // Delaunay triangle spanning the corner, (x_c + d e_1, x_c + d e_2, x_c),
    // is congruent to the interior ones (same R, same h): no circumradius
    // criterion (nor CGAL's Alpha_shape) can remove it. The exact α-shape of
    // such a cloud is the shape with each re-entrant corner chamfered by
    // half a cell: +d²/2 area, −2d + √2 d perimeter per corner (×length in 3D).
    const double chamfer_area = 0.5 * d * d, chamfer_perimeter = (std::sqrt(2.0) - 2.0) * d;
    // L: [0,2]x[0,1] ∪ [0,1]x[1,2], one re-entrant corner.
    check_shape<2>("2D L-shape",
                   grid_cloud<2>([&](const Point<2> &x) { return in(x[1], 0, 1) || in(x[0], 0, 1); }, {{20, 20}}, d),
                   3.0 + chamfer_area, 8.0 + chamfer_perimeter, 1, 3 * chamfer_area);
    // C: [0,2]^2 minus the open slot (0.6,2]x(0.8,1.2): a gap of 4 spacings,
    // two re-entrant corners.
    check_shape<2>("2D C-shape, gap 0.4 = 4h",
                   grid_cloud<2>([&](const Point<2> &x) { return !(x[0] > 0.6 + 1e-9 && x[1] > 0.8 + 1e-9 && x[1] < 1.2 - 1e-9); },
                                 {{20, 20}}, d),
                   4.0 - 1.4 * 0.4 + 2 * chamfer_area, 8.0 + 2 * 1.4 + 2 * chamfer_perimeter, 1, 6 * chamfer_area);
    // Two squares 0.4 = 4h apart.
    check_shape<2>("2D two blobs",
                   grid_cloud<2>([&](const Point<2> &x) { return !(x[0] > 1 + 1e-9 && x[0] < 1.4 - 1e-9); }, {{24, 10}}, d),
                   2.0, 8.0, 2, 0.0);
    // 3D L (extruded by 0.4; re-entrant edge of length 0.4) and two cubes.
    check_shape<3>("3D L-shape",
                   grid_cloud<3>([&](const Point<3> &x) { return in(x[1], 0, 0.5) || in(x[0], 0, 0.5); }, {{10, 10, 4}}, d),
                   (0.75 + chamfer_area) * 0.4, 2 * (0.75 + chamfer_area) + 0.4 * (4.0 + chamfer_perimeter), 1,
                   3 * chamfer_area * 0.4);
    check_shape<3>("3D two blobs",
                   grid_cloud<3>([&](const Point<3> &x) { return !(x[0] > 0.5 + 1e-9 && x[0] < 0.9 - 1e-9); }, {{14, 5, 5}}, d),
                   2 * 0.125, 2 * 6 * 0.25, 2, 0.0);
  }

  // -------------------------------------------------------------- crowded particles
  /// The short-edge test against a cluster of particles that sets its own
  /// h_p: four particles on a square of side 3 µm inside a cell of a 50 µm
  /// lattice. Their cells have mean edges of about 3–4 µm, so 0.2 h_p is
  /// below their spacing and the plain test keeps them all. With refinement
  /// the minimum element size (25 µm here) is the floor of h, and the
  /// cluster goes down to edges of at least 0.2 × 25 µm. Interior particles
  /// only: the area is kept exactly either way.
  void
  test_crowded_particles()
  {
    const double d    = 0.05e-3;
    auto         cloud = grid_cloud<2>([](const Point<2> &) { return true; }, {{20, 10}}, d);
    const double side = 3e-6;
    for (const auto &o : {Point<2>(0, 0), Point<2>(side, 0), Point<2>(0, side), Point<2>(side, side)})
      cloud.add_particle(Point<2>(10.3 * d, 5.4 * d) + o, 0);
    const double area = 20 * d * 10 * d;
    const auto   shortest = [](const SimplexMesh<2> &m) {
      double l = 1e30;
      for (const auto &c : m.cells)
        for (unsigned int i = 0; i < 3; ++i)
          l = std::min(l, m.vertices[c[i]].distance(m.vertices[c[(i + 1) % 3]]));
      return l;
    };
    RemeshParameters plain;
    const auto       kept = Remesher<2>(plain).remesh(cloud, area, 0);
    std::printf("[crowded, plain short-edge test] %s\n", kept.report.summary().c_str());
    check(std::abs(shortest(kept.mesh) - side) < 1e-12, "crowded, plain test: the 3 um edges stay",
          shortest(kept.mesh), side);
    RemeshParameters refined;
    refined.adaptive_refinement = true;
    refined.min_element_size    = 0.5 * d;
    const auto floored          = Remesher<2>(refined).remesh(cloud, area, 0);
    std::printf("[crowded, floor 25 um] %s\n", floored.report.summary().c_str());
    check(shortest(floored.mesh) >= 0.2 * refined.min_element_size,
          "crowded, with the minimum element size as floor: shortest edge >= 5 um", shortest(floored.mesh),
          0.2 * refined.min_element_size);
    check_equal(floored.report.removed_short_edge, 3, "crowded, floor: particles of the cluster removed");
    check(std::abs(floored.report.measure_after - area) < 1e-12 * area, "crowded, floor: area kept",
          std::abs(floored.report.measure_after - area), 1e-12 * area);
  }

  // -------------------------------------------------------------- material that grew
  /// Remeshing/Preserve material. (a) The hard case that motivated it
  /// (tests/data/chip_back_pocket_2d.csv): the particles and cells of the
  /// 0.1 mm cut2d on a jittered lattice before the remesh in which the plain
  /// α-shape carved a pocket of 7 stretched cells into the back of the chip,
  /// −1.01% of the area, and the run stopped. With the rule the remesh keeps
  /// the area. (b) Two blocks 4h apart, each with its own previous cells: the
  /// simplices across the gap lie outside the previous mesh, so the gap still
  /// opens and nothing is inserted.
  void
  test_preserve_material()
  {
    ParticleCloud<2> chip;
    double           area = 0;
    {
      const std::string path = std::string(PFEM_CUT_SOURCE_DIR) + "/tests/data/chip_back_pocket_2d.csv";
      std::ifstream     in(path);
      AssertThrow(in, ExcMessage("cannot read " + path));
      std::string line;
      bool        cells = false;
      while (std::getline(in, line))
        {
          if (line.rfind("#", 0) == 0)
            {
              const auto k = line.find("Mesh area [m^2]:");
              if (k != std::string::npos)
                area = std::stod(line.substr(k + 16));
              continue;
            }
          if (line.empty() || line[0] == 'x' || line[0] == 'v')
            {
              cells = cells || (!line.empty() && line[0] == 'v');
              continue;
            }
          std::replace(line.begin(), line.end(), ',', ' ');
          std::istringstream row(line);
          if (cells)
            for (unsigned int v = 0; v < 3; ++v)
              {
                unsigned int i;
                row >> i;
                chip.previous_cells.push_back(i);
              }
          else
            {
              double x, y;
              row >> x >> y;
              chip.add_particle(Point<2>(x, y), 0);
            }
        }
    }
    check_equal(chip.size(), 721, "chip pocket: particles read");
    check_equal(chip.previous_cells.size(), 3 * 1325, "chip pocket: cell indices read");

    RemeshParameters plain;
    plain.preserve_material = false;
    const auto r0           = Remesher<2>(plain).remesh(chip, area, 1);
    std::printf("[chip pocket, plain alpha-shape] %s\n", r0.report.summary().c_str());
    check(!r0.report.success && r0.report.relative_change < -0.01,
          "chip pocket, plain alpha-shape: loses > 1% of the area (fails)", r0.report.relative_change, -0.01);

    const auto r1 = Remesher<2>(RemeshParameters()).remesh(chip, area, 1);
    std::printf("[chip pocket, preserve material] %s\n", r1.report.summary().c_str());
    check(r1.report.success, "chip pocket, preserve material: remesh succeeds", r1.report.success, 1);
    check(std::abs(r1.report.relative_change) < 1e-3, "chip pocket, preserve material: |area change|",
          std::abs(r1.report.relative_change), 1e-3);
    check(r1.report.inserted_preserving > 0 && r1.report.inserted_preserving <= 20,
          "chip pocket, preserve material: particles inserted (1..20)", r1.report.inserted_preserving, 20);
    check_equal(r1.report.bodies, 1, "chip pocket, preserve material: bodies");

    // (b) Two 10x10 blocks of spacing 0.1, [0,1]^2 and [1.4,2.4]x[0,1].
    ParticleCloud<2> blobs;
    for (const double shift : {0.0, 1.4})
      {
        const auto         m     = block<2>({10, 10}, {1.0, 1.0});
        const unsigned int first = blobs.size();
        for (const auto &x : m.vertices)
          blobs.add_particle(Point<2>(x[0] + shift, x[1]), 0);
        for (const auto &c : m.cells)
          for (const unsigned int v : c)
            blobs.previous_cells.push_back(first + v);
      }
    const auto r2 = Remesher<2>(RemeshParameters()).remesh(blobs, 2.0, 2);
    std::printf("[two blobs, preserve material] %s\n", r2.report.summary().c_str());
    check_equal(r2.report.bodies, 2, "two blobs, preserve material: the gap opens (bodies)");
    check_equal(r2.report.inserted_preserving, 0, "two blobs, preserve material: nothing inserted");
    check(std::abs(r2.report.measure_after - 2.0) < 1e-12, "two blobs, preserve material: measure",
          std::abs(r2.report.measure_after - 2.0), 1e-12);

    // The parameter: on by default, false switches it off.
    for (const std::string value : {"", "true", "false"})
      {
        ParameterHandler prm;
        RemeshParameters::declare_parameters(prm);
        if (!value.empty())
          prm.parse_input_from_string("subsection Remeshing\n set Preserve material = " + value + "\nend\n");
        RemeshParameters p;
        p.parse_parameters(prm);
        check_equal(p.preserve_material, value != "false", "Preserve material = " + (value.empty() ? "default" : value));
      }
  }

  // -------------------------------------------------------------- quality
  template <int dim>
  void
  test_quality()
  {
    // A near-duplicate particle (1e-3 h away) and a nearly coplanar/collinear
    // cluster inside a block: one node must go, no sliver must remain.
    const auto mesh  = dim == 2 ? block<dim>({10, 10}, {1.0, 1.0}) : block<dim>({6, 6, 6}, {1.0, 1.0, 1.0});
    auto       cloud = make_particle_cloud(mesh);
    Point<dim> c;
    for (unsigned int d = 0; d < dim; ++d)
      c[d] = 0.5;
    Point<dim> near = c;
    near[0] += 1e-4;
    cloud.add_particle(near, 0);
    Remesher<dim> remesher{RemeshParameters()};
    const auto    r = remesher.remesh(cloud, mesh.total_measure(), 1);
    std::printf("[%dD quality] %s\n", dim, r.report.summary().c_str());
    check_equal(r.report.removed_short_edge, 1, std::to_string(dim) + "D quality: short-edge removals");
    check(std::abs(r.report.relative_change) < 1e-12, std::to_string(dim) + "D quality: measure change",
          std::abs(r.report.relative_change), 1e-12);
    const double h = 1.0 / (dim == 2 ? 10 : 6);
    const double ref = dim == 2 ? std::sqrt(3.0) / 4 * h * h : h * h * h / (6 * std::sqrt(2.0));
    const double sf = RemeshParameters().sliver_factor;
    check(r.report.min_cell_measure > sf * ref, std::to_string(dim) + "D quality: min cell measure / regular",
          r.report.min_cell_measure / ref, sf);
    // The cell counters describe the final triangulation: remeshing the
    // result (nothing left to remove) finds the same one. In 3D the first
    // pass flips a sliver next to the near-duplicate pair, the final
    // triangulation (the plain lattice) has none.
    const auto again = remesher.remesh(r.cloud, mesh.total_measure(), 1);
    std::printf("[%dD quality, again] %s\n", dim, again.report.summary().c_str());
    check_equal(removal_total(again.report) + again.report.inserted, 0,
                std::to_string(dim) + "D quality: remeshing the result removes nothing");
    check_equal(r.report.flipped_sliver, again.report.flipped_sliver,
                std::to_string(dim) + "D quality: slivers flipped = those of the final triangulation");
    check_equal(r.report.alpha_removed_cells, again.report.alpha_removed_cells,
                std::to_string(dim) + "D quality: alpha-removed cells = those of the final triangulation");
  }

  // -------------------------------------------------------------- refinement
  template <int dim>
  void
  test_refinement()
  {
    const auto mesh = dim == 2 ? block<dim>({16, 16}, {1.0, 1.0}) : block<dim>({6, 6, 6}, {1.0, 1.0, 1.0});
    auto       cloud = make_particle_cloud(mesh, {"pp", "lin"});
    for (unsigned int p = 0; p < cloud.size(); ++p)
      {
        const auto &x      = cloud.positions[p];
        cloud.field(p, 0) = std::exp(-(x - Point<dim>()).norm_square() / 0.1);
        cloud.field(p, 1) = 1 + 2 * x[0] - 3 * x[1];
      }
    RemeshParameters prm;
    // The cells the refinement sees: those of a plain remesh.
    const auto plain = Remesher<dim>(prm).remesh(cloud, mesh.total_measure());
    std::vector<double> power(plain.mesh.cells.size());
    for (unsigned int c = 0; c < power.size(); ++c)
      {
        double s = 0;
        for (const unsigned int v : plain.mesh.cells[c])
          s += plain.cloud.field(v, 0);
        power[c] = plain.mesh.cell_measure(c) * s / (dim + 1);
      }
    auto sorted = power;
    std::sort(sorted.begin(), sorted.end());
    // TOL halfway between two distinct values near the 80% quantile.
    unsigned int k = sorted.size() * 8 / 10;
    while (k + 1 < sorted.size() && sorted[k + 1] - sorted[k] < 1e-9 * sorted.back())
      ++k;
    prm.adaptive_refinement  = true;
    prm.refinement_tolerance = 0.5 * (sorted[k] + sorted[k + 1]);
    prm.coarsening_factor    = 0; // this test is about insertion only
    // Where a particle may go in cell c: its centroid if interior, the
    // centroid of a boundary face if it has one (then it stays on the surface).
    std::set<std::array<unsigned int, dim>> bfaces;
    for (const auto &f : plain.mesh.boundary_faces)
      {
        auto k = f.vertices;
        std::sort(k.begin(), k.end());
        bfaces.insert(k);
      }
    std::vector<std::vector<Point<dim>>> allowed; // per refined cell
    for (unsigned int c = 0; c < power.size(); ++c)
      if (power[c] > prm.refinement_tolerance)
        {
          std::vector<Point<dim>> where;
          for (unsigned int i = 0; i <= dim; ++i)
            {
              std::array<unsigned int, dim> k;
              unsigned int                  kk = 0;
              Point<dim>                    x;
              for (unsigned int v = 0; v <= dim; ++v)
                if (v != i)
                  {
                    k[kk++] = plain.mesh.cells[c][v];
                    x += plain.mesh.vertices[plain.mesh.cells[c][v]] / double(dim);
                  }
              std::sort(k.begin(), k.end());
              if (bfaces.count(k))
                where.push_back(x);
            }
          if (where.empty())
            {
              Point<dim> x;
              for (const unsigned int v : plain.mesh.cells[c])
                x += plain.mesh.vertices[v] / double(dim + 1);
              where.push_back(x);
            }
          allowed.push_back(where);
        }
    const auto r = Remesher<dim>(prm).remesh(cloud, mesh.total_measure(), 1, 0);
    std::printf("[%dD refinement, centroid, TOL %.4e] %s\n", dim, prm.refinement_tolerance, r.report.summary().c_str());
    check_equal(r.report.inserted, allowed.size(), std::to_string(dim) + "D refinement: inserted = #cells with P_K > TOL");
    unsigned int matched = 0, n_new = 0;
    double       lin_err = 0;
    std::vector<char> used(allowed.size(), 0);
    for (unsigned int p = 0; p < r.cloud.size(); ++p)
      if (r.source[p] == numbers::invalid_unsigned_int)
        {
          ++n_new;
          const auto &x = r.cloud.positions[p];
          bool found = false;
          for (unsigned int e = 0; e < allowed.size() && !found; ++e)
            if (!used[e])
              for (const auto &y : allowed[e])
                if (y.distance(x) < 1e-14)
                  {
                    used[e] = 1;
                    found   = true;
                    ++matched;
                    break;
                  }
          lin_err = std::max(lin_err, std::abs(r.cloud.field(p, 1) - (1 + 2 * x[0] - 3 * x[1])));
        }
    const auto &expected = allowed;
    check_equal(n_new, expected.size(), std::to_string(dim) + "D refinement: new particles in the output");
    check_equal(matched, expected.size(), std::to_string(dim) + "D refinement: one new particle in each P_K > TOL cell, none elsewhere");
    check(lin_err < 1e-13, std::to_string(dim) + "D refinement: linear field at new particles", lin_err, 1e-13);
    check(std::abs(r.report.relative_change) < 1e-12, std::to_string(dim) + "D refinement: measure change",
          std::abs(r.report.relative_change), 1e-12);

    // The three insertion rules: mesh quality after 3 refinement passes
    // (radius ratio dim·r_in/R: 1 for the regular simplex).
    for (const auto rule : {RemeshParameters::InsertionRule::centroid, RemeshParameters::InsertionRule::circumcenter,
                            RemeshParameters::InsertionRule::longest_edge})
      {
        RemeshParameters q = prm;
        q.insertion_rule   = rule;
        ParticleCloud<dim> c = cloud;
        double             m = mesh.total_measure();
        RemeshResult<dim>  rr;
        for (unsigned int pass = 0; pass < 3; ++pass)
          {
            rr = Remesher<dim>(q).remesh(c, m, 1, 0);
            c  = rr.cloud;
            m  = rr.report.measure_after;
          }
        double min_q = 1, sum_q = 0;
        for (unsigned int cc = 0; cc < rr.mesh.cells.size(); ++cc)
          {
            // radius ratio = dim * inradius / circumradius
            std::array<Point<dim>, dim + 1> x;
            for (unsigned int v = 0; v <= dim; ++v)
              x[v] = rr.mesh.vertices[rr.mesh.cells[cc][v]];
            const double vol = rr.mesh.cell_measure(cc);
            double       area = 0;
            for (unsigned int s = 0; s <= dim; ++s)
              {
                std::array<Point<dim>, dim> f;
                unsigned int                kk = 0;
                for (unsigned int v = 0; v <= dim; ++v)
                  if (v != s)
                    f[kk++] = x[v];
                if constexpr (dim == 2)
                  area += f[0].distance(f[1]);
                else
                  area += 0.5 * cross_product_3d(f[1] - f[0], f[2] - f[0]).norm();
              }
            const double rin = dim * vol / area;
            double       R;
            if constexpr (dim == 2)
              R = x[0].distance(x[1]) * x[1].distance(x[2]) * x[2].distance(x[0]) / (4 * vol);
            else
              {
                const Tensor<1, 3> a = x[1] - x[0], b = x[2] - x[0], e = x[3] - x[0];
                R = (a.norm_square() * cross_product_3d(b, e) + b.norm_square() * cross_product_3d(e, a) +
                     e.norm_square() * cross_product_3d(a, b))
                      .norm() /
                    (12 * vol);
              }
            const double qq = dim * rin / R;
            min_q           = std::min(min_q, qq);
            sum_q += qq;
          }
        const char *names[] = {"centroid", "circumcenter", "longest edge"};
        std::printf("[%dD insertion rule %-12s] 3 passes: particles %u, cells %zu, radius ratio min %.3f mean %.3f, "
                    "measure change %.2e\n",
                    dim, names[int(rule)], c.size(), rr.mesh.cells.size(), min_q, sum_q / rr.mesh.cells.size(),
                    m / mesh.total_measure() - 1);
        check(rr.report.success && std::abs(m / mesh.total_measure() - 1) < 1e-3,
              std::string(dim == 2 ? "2D" : "3D") + " rule " + names[int(rule)] + ": measure change after 3 passes",
              std::abs(m / mesh.total_measure() - 1), 1e-3);
      }

    // Coarsening where the plastic power is far below TOL: only interior,
    // untagged particles go; the measure is unchanged.
    RemeshParameters cprm    = prm;
    cprm.coarsening_factor   = 0.5;
    const auto rc            = Remesher<dim>(cprm).remesh(cloud, mesh.total_measure(), 1, 0);
    std::printf("[%dD coarsening] %s\n", dim, rc.report.summary().c_str());
    unsigned int tagged_lost = 0;
    {
      std::set<unsigned int> kept(rc.source.begin(), rc.source.end());
      for (unsigned int p = 0; p < cloud.size(); ++p)
        tagged_lost += (cloud.boundary_tags[p] != 0 && kept.count(p) == 0);
    }
    check(rc.report.removed_coarsening > 0, std::to_string(dim) + "D coarsening: particles removed",
          rc.report.removed_coarsening, 1);
    check_equal(tagged_lost, 0, std::to_string(dim) + "D coarsening: tagged particles removed");
    check(std::abs(rc.report.relative_change) < 1e-12, std::to_string(dim) + "D coarsening: measure change",
          std::abs(rc.report.relative_change), 1e-12);
  }

  // -------------------------------------------------------------- determinism
  template <int dim>
  void
  test_determinism()
  {
    const auto mesh  = dim == 2 ? block<dim>({30, 20}, {1.5, 1.0}) : block<dim>({8, 8, 8}, {1.0, 1.0, 1.0});
    auto       cloud = make_particle_cloud(mesh, {"pp"});
    // Deterministic pseudo-random jitter (LCG), to break the grid symmetry.
    std::uint64_t state = 12345;
    auto          rnd   = [&]() {
      state = state * 6364136223846793005ULL + 1442695040888963407ULL;
      return double(state >> 11) / double(1ULL << 53) - 0.5;
    };
    for (unsigned int p = 0; p < cloud.size(); ++p)
      {
        if (cloud.boundary_tags[p] == 0)
          for (unsigned int d = 0; d < dim; ++d)
            cloud.positions[p][d] += 0.3 * rnd() / 8;
        cloud.field(p, 0) = 1e3 * cloud.positions[p][0];
      }
    RemeshParameters prm;
    prm.adaptive_refinement  = true;
    prm.refinement_tolerance = dim == 2 ? 0.5 : 0.1;
    const auto a = Remesher<dim>(prm).remesh(cloud, 0, 0, 0);
    const auto b = Remesher<dim>(prm).remesh(cloud, 0, 0, 0);
    const bool same =
      a.mesh.vertices.size() == b.mesh.vertices.size() && a.mesh.cells == b.mesh.cells &&
      std::memcmp(a.mesh.vertices.data(), b.mesh.vertices.data(), sizeof(Point<dim>) * a.mesh.vertices.size()) == 0 &&
      a.cloud.values == b.cloud.values && a.mesh.boundary_faces.size() == b.mesh.boundary_faces.size();
    std::printf("[%dD determinism] %s\n", dim, a.report.summary().c_str());
    check(same, std::to_string(dim) + "D determinism: two runs bit-identical (cells " +
                  std::to_string(a.mesh.cells.size()) + ")",
          0, 0);
  }

  // -------------------------------------------------------------- failure, input
  void
  test_failures_and_input()
  {
    const auto mesh  = block<2>({10, 5}, {2.0, 1.0});
    const auto cloud = make_particle_cloud(mesh);
    const auto r1    = Remesher<2>(RemeshParameters()).remesh(cloud, 1.5 * mesh.total_measure(), 1);
    std::printf("[fail: volume] %s\n", r1.report.summary().c_str());
    check(!r1.report.success && !r1.report.message.empty(), "measure loss beyond the limit is reported as failure", 0, 0);
    // One body where two were: no particle dropped, so the two merged (a
    // fragment that touched its body again), which is not a failure.
    const auto r2 = Remesher<2>(RemeshParameters()).remesh(cloud, mesh.total_measure(), 2);
    std::printf("[merge] %s\n", r2.report.summary().c_str());
    check(r2.report.success && r2.report.bodies == 1 && r2.report.bodies_merged == 1,
          "2 bodies before, 1 after, no particle dropped: a merge, reported, not a failure", r2.report.bodies_merged, 1);
    // A body below Minimum cells per body goes with its particles: the
    // 0.2 x 1 strip of two blobs 1.2 apart (40 cells) at a minimum of 100.
    // That is what the minimum asks for, so the body count does not fail;
    // the measure check decides whether the loss (1/6 of the area here) is
    // acceptable. (The α-shape isolating particles of a body is a failure:
    // pfem_stored_failures, one-cell flake.)
    {
      const double d = 0.1;
      const auto   blobs =
        grid_cloud<2>([&](const Point<2> &x) { return x[0] < 1 + 1e-9 || x[0] > 2.2 - 1e-9; }, {{24, 10}}, d);
      RemeshParameters p;
      p.min_cells_per_body = 100; // the strip has 2 x 10 x 2 = 40 cells
      const auto r3        = Remesher<2>(p).remesh(blobs, 1.2, 2);
      std::printf("[fail: small body, default measure check] %s\n", r3.report.summary().c_str());
      check(!r3.report.success && r3.report.message.find("area/volume changed") != std::string::npos &&
              r3.report.removed_small_body == 33,
            "a body below the minimum dropped, 1/6 of the area: the measure check fails", r3.report.removed_small_body,
            33);
      p.max_measure_change = 0.5; // let the strip's area (1/6) through
      const auto r4        = Remesher<2>(p).remesh(blobs, 1.2, 2);
      std::printf("[small body dropped] %s\n", r4.report.summary().c_str());
      check(r4.report.success && r4.report.bodies == 1 && r4.report.bodies_merged == 0 &&
              std::abs(r4.report.relative_change + 1.0 / 6.0) < 1e-12,
            "a body below the minimum dropped within the measure limit: success, 1 body, -1/6 of the area",
            r4.report.relative_change, -1.0 / 6.0);
    }

    auto expect_error = [](const std::string &param, const std::function<void(RemeshParameters &)> &set) {
      ParameterHandler prm;
      RemeshParameters::declare_parameters(prm);
      RemeshParameters p;
      set(p);
      bool        thrown = false;
      std::string name;
      try
        {
          p.check();
        }
      catch (const InputError &e)
        {
          thrown = true;
          name   = e.parameter;
          std::printf("     InputError: %s\n", e.what());
        }
      check(thrown && name == param, "bad input names " + param, 0, 0);
    };
    expect_error("Remeshing/Alpha", [](RemeshParameters &p) { p.alpha = 0.5; });
    expect_error("Remeshing/Maximum element size", [](RemeshParameters &p) {
      p.min_element_size = 1e-3;
      p.max_element_size = 1e-4;
    });
    expect_error("Remeshing/Refinement tolerance", [](RemeshParameters &p) { p.refinement_tolerance = 0; });
    // Through the ParameterHandler.
    ParameterHandler prm;
    RemeshParameters::declare_parameters(prm);
    prm.parse_input_from_string("subsection Remeshing\n set Alpha = 0.3\nend\n");
    bool thrown = false;
    try
      {
        RemeshParameters p;
        p.parse_parameters(prm);
      }
    catch (const InputError &e)
      {
        thrown = e.parameter == "Remeshing/Alpha";
      }
    check(thrown, "parse_parameters rejects Alpha = 0.3", 0, 0);
  }
} // namespace

int
main()
{
  try
    {
      test_undeformed<2>();
      test_undeformed<3>();
      test_particle_near_side_plane();
      test_alpha_shapes();
      test_preserve_material();
      test_crowded_particles();
      test_quality<2>();
      test_quality<3>();
      test_refinement<2>();
      test_refinement<3>();
      test_determinism<2>();
      test_determinism<3>();
      test_failures_and_input();
      test_deformed_all<2>();
      test_deformed_all<3>();
    }
  catch (const std::exception &e)
    {
      std::printf("FAIL exception: %s\n", e.what());
      return 1;
    }
  std::printf("%s: %d failure(s)\n", failures ? "FAILED" : "PASSED", failures);
  return failures ? 1 : 0;
}
