// Boundary conditions on tagged vertices (MixedMechanics::set_vertex_tags):
// a vertex whose tags carry a boundary id gets that boundary's conditions
// whether or not one of its faces has the id. The PFEM step relies on it:
// the α-shape can take away every face of a plane at a particle (the side
// of a chip in the 3D slice), and the particle must keep u_z = 0. The
// column of mechanics_body_force (base fixed, sides on rollers, its own
// weight) with one vertex of its free top tagged with the base's id: that
// vertex is then fixed, its increment exactly zero, and every other top
// vertex still moves down. Without the tags it moves like the others:
// uniaxial strain, 1 against the top's mean within 1e-2 (measured 2.8e-3
// in 2D and 9e-5 in 3D, the P1 discretization of 10 layers).
#include <pfem_cut/constitutive/j2_plasticity.h>
#include <pfem_cut/geometry/initial_geometry.h>
#include <pfem_cut/mechanics/mixed_mechanics.h>

#include <deal.II/base/mpi.h>

#include "column.h"

#include <cmath>
#include <iostream>

using namespace pfem_cut;

namespace
{
  /// The top vertices' vertical increments after one load step, with the
  /// vertex `tagged` carrying the base's tag (none if invalid).
  template <int dim>
  std::vector<double>
  top_increments(const NeoHooke &model, unsigned int &tagged, bool with_tags)
  {
    const double              H = 1.0, W = 0.2, rho_g = 1e7;
    std::vector<double>       upper(dim, W);
    std::vector<unsigned int> cells(dim, 2);
    upper[1] = H;
    cells[1] = 10;
    const SimplexMesh<dim> mesh =
      make_initial_mesh<dim>(GeometryParameters::box(std::vector<double>(dim, 0.0), upper, cells));
    Triangulation<dim>     tria;
    build_triangulation(mesh, tria);
    std::vector<unsigned int> top;
    for (unsigned int v = 0; v < tria.n_vertices(); ++v)
      if (tria.vertex_used(v) && std::abs(tria.get_vertices()[v][1] - H) < 1e-12)
        top.push_back(v);
    tagged = top[top.size() / 2];

    SolverParameters    solver;
    MixedMechanics<dim> mech(model, solver);
    if (with_tags)
      {
        std::vector<std::uint64_t> tags(tria.n_vertices(), 0);
        tags[tagged] = std::uint64_t(1) << 2;
        mech.set_vertex_tags(tags);
      }
    mech.setup(tria);
    const MechanicalBoundaryConditions<dim> bc = column_conditions<dim>(rho_g);
    const NewtonReport r = mech.solve_step(0.0, 1.0, bc);
    std::vector<double> uy;
    if (!r.converged)
      return uy;
    mech.commit();
    for (const unsigned int v : top)
      if (v != tagged)
        uy.push_back(mech.vertex_increment()[v][1]);
    uy.push_back(mech.vertex_increment()[tagged][1]);
    return uy;
  }

  template <int dim>
  bool
  check(const NeoHooke &model)
  {
    unsigned int tagged = 0;
    const auto   plain  = top_increments<dim>(model, tagged, false);
    const auto   held   = top_increments<dim>(model, tagged, true);
    if (plain.empty() || held.empty())
      {
        std::cout << "FAIL " << dim << "D: Newton did not converge" << std::endl;
        return false;
      }
    // The last entry is the tagged vertex; the others the rest of the top.
    double plain_mean = 0, slowest = -1e300;
    for (unsigned int k = 0; k + 1 < held.size(); ++k)
      {
        plain_mean += plain[k] / (plain.size() - 1);
        slowest = std::max(slowest, held[k]);
      }
    const double untagged = plain.back() / plain_mean, fixed = std::abs(held.back());
    const bool   ok       = fixed == 0.0 && slowest < 0 && std::abs(untagged - 1) < 1e-2;
    std::cout << (ok ? "PASS " : "FAIL ") << dim << "D: tagged top vertex increment " << fixed
              << " (exactly 0), other top vertices move down (largest " << slowest << " < 0); without the tag it "
              << "moves as " << untagged << " times the other top vertices' mean (1 within 1e-2: uniaxial strain)" << std::endl;
    return ok;
  }
} // namespace

int
main(int argc, char **argv)
{
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  const NeoHooke                           model;
  const bool                               in_2d = check<2>(model), in_3d = check<3>(model);
  return in_2d && in_3d ? 0 : 1;
}
