// The contact measure of a boundary vertex on a graded mesh is its own share
// of the boundary, not a mean face size: a 2D box graded along x (power 2,
// top spacing from 7.8 µm at x = 0 to 0.24 mm at x = L, a ratio of 31, as
// steep as an adaptively refined cut2d surface) pressed uniformly by the flat
// flank face of a tool at rest.
//  1. Every top vertex inside the top edge carries half of its two top faces,
//     (x_{k+1} − x_{k−1})/2, to 1e-12; a top corner half of its top face plus
//     half of the side face below it.
//  2. The penalty force of every top vertex is ε_N g_eff times that share,
//     and the summed normal force over the top is ε_N g_eff (L + H/n_y): the
//     top length plus the two corners' side halves.
//  3. No interior vertex has a boundary measure.
#include <deal.II/base/mpi.h>

#include <pfem_cut/constitutive/j2_plasticity.h>
#include <pfem_cut/contact/penalty_contact.h>
#include <pfem_cut/geometry/initial_geometry.h>
#include <pfem_cut/geometry/simplex_mesh.h>
#include <pfem_cut/mechanics/mixed_mechanics.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "test_checks.h"

using namespace pfem_cut;

namespace
{
  using test_checks::check;
  const double       L = 2e-3, H = 1e-3;
  const unsigned int n_x = 16, n_y = 8;
  const double       g = 0.5e-6; // penetration of the whole top face

  bool
  on_top(const Point<2> &x)
  {
    return std::abs(x[1] - H) < 1e-12 * H;
  }

  /// Checks 1 and 3: each boundary vertex's measure against its own faces.
  void
  check_vertex_shares(const std::vector<Point<2>> &x, const std::vector<double> &measure)
  {
    std::vector<double> top_x;
    for (const auto &p : x)
      if (on_top(p))
        top_x.push_back(p[0]);
    std::sort(top_x.begin(), top_x.end());
    check(top_x.size() == n_x + 1, "top vertices", top_x.size(), n_x + 1, 0);
    check(top_x[1] - top_x[0] < (top_x[n_x] - top_x[n_x - 1]) / 30, "grading: first/last top spacing < 1/30",
          (top_x[1] - top_x[0]) / (top_x[n_x] - top_x[n_x - 1]), 1.0 / 30, 0);
    double worst = 0, interior_max = 0;
    for (unsigned int v = 0; v < x.size(); ++v)
      {
        if (!on_top(x[v]))
          {
            const bool side = x[v][0] < 1e-12 * L || x[v][0] > (1 - 1e-12) * L || x[v][1] < 1e-12 * H;
            if (!side)
              interior_max = std::max(interior_max, measure[v]);
            continue;
          }
        const unsigned int k = std::lower_bound(top_x.begin(), top_x.end(), x[v][0] - 1e-12 * L) - top_x.begin();
        double             share;
        if (k == 0)
          share = 0.5 * (top_x[1] - top_x[0] + H / n_y);
        else if (k == n_x)
          share = 0.5 * (top_x[n_x] - top_x[n_x - 1] + H / n_y);
        else
          share = 0.5 * (top_x[k + 1] - top_x[k - 1]);
        worst = std::max(worst, std::abs(measure[v] - share) / share);
      }
    check(worst < 1e-12, "top vertex measure = half its own faces (max rel. error)", worst, 0, 1e-12);
    check(interior_max == 0, "interior vertices: no boundary measure", interior_max, 0, 0);
  }

  /// Check 2: the penalty force of the pressed top, vertex by vertex.
  void
  check_forces(const std::vector<Point<2>> &x, const std::vector<double> &measure)
  {
    ToolParameters tp;
    tp.edge_radius  = 0.4e-3;
    tp.tip_position = Point<2>(-0.1e-3, H - g); // the flank face y = H − g covers the whole top
    tp.velocity     = Tensor<1, 2>();
    ContactParameters cp;
    RigidTool<2>      tool(tp);
    PenaltyContact<2> contact(tool, cp);

    std::vector<ContactPoint<2>> points;
    contact.surface().detect(x, nullptr, measure, 0.0, 0.0, points);
    check(points.size() == n_x + 1, "vertices in contact = the top vertices", points.size(), n_x + 1, 0);
    double       slope;
    const double g_eff = cp.effective_penetration(g, slope);
    double       worst = 0, sum_fy = 0;
    for (const auto &p : points)
      {
        Tensor<1, 2> f;
        contact.point_force(p, Tensor<1, 2>(), 0.0, f, nullptr);
        const double expected = slope * g_eff * measure[p.vertex];
        worst = std::max(worst, std::abs(-f[1] - expected) / expected);
        sum_fy += f[1];
      }
    check(worst < 1e-11, "vertex force = eps_N g_eff x own share (max rel. error)", worst, 0, 1e-11);
    const double total = slope * g_eff * (L + H / n_y);
    check(std::abs(-sum_fy - total) < 1e-12 * total, "summed normal force = eps_N g_eff (L + H/n_y) [N/m]", -sum_fy,
          total, 1e-12);
  }
} // namespace

int
main(int argc, char **argv)
{
  Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  GeometryParameters geo = GeometryParameters::box({0.0, 0.0}, {L, H}, {n_x, n_y});
  geo.grading            = {2.0, 1.0};
  const SimplexMesh<2> mesh = make_initial_mesh<2>(geo);
  Triangulation<2>     tria;
  build_triangulation(mesh, tria);
  NeoHooke model;
  MixedMechanics<2> mechanics(model, SolverParameters());
  mechanics.setup(tria);

  const std::vector<Point<2>> &x = tria.get_vertices();
  check_vertex_shares(x, mechanics.vertex_boundary_measure());
  check_forces(x, mechanics.vertex_boundary_measure());
  return test_checks::finish();
}
