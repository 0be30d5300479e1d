// A column under its own weight (Eq. 1 with the body force ρb of R_u,
// doc/theory.md "Residuals"): elastic Neo-Hooke, plane strain (2D) and 3D,
// base fixed, top free, sides on rollers. The sides allow no lateral
// displacement, so the state is uniaxial strain and equilibrium alone gives
//   σ_yy(y) = −ρg (H − y),
// whatever the lateral stresses; in the small-strain limit the displacement
// is u_y(y) = −ρg (H y − y²/2) / M with the constrained modulus M = κ + 4μ/3.
// ρg = 1e7 N/m³ (a scaled gravity) on H = 1 m gives strains of 3.5e-5: the
// finite-strain terms are of that relative size. Tolerances: 1e-4 of ρgH
// for the stress (measured 1.7e-5, the finite-strain level: the stress
// averaged over a layer of cells is exact for P1), 5e-3 of the top
// displacement, the P1–P1/PPP discretization error of 20 layers (measured
// 5.5e-4 in 2D and 1.6e-3 in 3D; 2.6e-3 and 3.9e-3 with 10 layers, 1.9e-4
// and 7.1e-4 with 40). At most 4 Newton iterations: the tangent of the
// body-force term is exact.
#include <pfem_cut/constitutive/j2_plasticity.h>
#include <pfem_cut/geometry/initial_geometry.h>
#include <pfem_cut/mechanics/mixed_mechanics.h>

#include <deal.II/base/mpi.h>

#include "column.h"

#include <iostream>

using namespace pfem_cut;

template <int dim>
bool
check(const NeoHooke &model)
{
  const double H = 1.0, W = 0.2, rho_g = 1e7, stress_tolerance = 1e-4, displacement_tolerance = 5e-3;
  std::vector<double>       upper(dim, W);
  std::vector<unsigned int> cells(dim, 2);
  upper[1] = H;
  cells[1] = 20;
  const GeometryParameters g    = GeometryParameters::box(std::vector<double>(dim, 0.0), upper, cells);
  const SimplexMesh<dim>   mesh = make_initial_mesh<dim>(g);
  Triangulation<dim>       tria;
  build_triangulation(mesh, tria);

  SolverParameters    solver;
  MixedMechanics<dim> mech(model, solver);
  mech.setup(tria);

  // Box ids: 2d the lower and 2d+1 the upper side of axis d.
  const MechanicalBoundaryConditions<dim> bc = column_conditions<dim>(rho_g);

  std::vector<unsigned int> top;
  for (unsigned int v = 0; v < tria.n_vertices(); ++v)
    if (tria.vertex_used(v) && std::abs(tria.get_vertices()[v][1] - H) < 1e-12)
      top.push_back(v);

  const NewtonReport r = mech.solve_step(0.0, 1.0, bc);
  if (!r.converged)
    {
      std::cout << "FAIL " << dim << "D: " << r.failure << std::endl;
      return false;
    }
  mech.commit();

  // σ = τ / J with τ = p 1 + μ dev b̄ᵉ (Neo-Hooke), per cell (f is
  // constant on a P1 simplex, and so is the stress of an elastic point),
  // averaged over each layer of cells by volume: the P1 pressure is linear
  // and the layer's cell centroids average to its mid-height, where the
  // layer's constant strain is the exact one. Compared there.
  const double        mu     = model.shear_modulus();
  const double        layer  = H / cells[1];
  std::vector<double> layer_stress(cells[1], 0.0), layer_volume(cells[1], 0.0);
  const auto         &p      = mech.vertex_pressure();
  for (const auto &cell : tria.active_cell_iterators())
    {
      double p_mean = 0;
      for (const unsigned int v : cell->vertex_indices())
        p_mean += p[cell->vertex_index(v)] / cell->n_vertices();
      const MaterialState &s    = mech.states()[cell->active_cell_index() * mech.n_q_points()];
      const double         s_yy = mu * (s.be_bar[1][1] - trace(s.be_bar) / 3.0);
      const unsigned int   l    = std::min<unsigned int>(cell->center()[1] / layer, cells[1] - 1);
      layer_stress[l] += (p_mean + s_yy) / s.J * cell->measure();
      layer_volume[l] += cell->measure();
    }
  double stress_error = 0;
  for (unsigned int l = 0; l < cells[1]; ++l)
    {
      const double y     = (l + 0.5) * layer;
      const double exact = -rho_g * (H - y);
      stress_error = std::max(stress_error, std::abs(layer_stress[l] / layer_volume[l] - exact) / (rho_g * H));
    }

  // Displacement of the top (the vertices have moved by the increment).
  const double M     = model.bulk_modulus() + 4.0 * mu / 3.0;
  const double exact = -rho_g * H * H / (2.0 * M);
  double       top_error = 0;
  for (const unsigned int v : top)
    top_error = std::max(top_error, std::abs(mech.vertex_increment()[v][1] - exact) / std::abs(exact));

  const bool ok = stress_error < stress_tolerance && top_error < displacement_tolerance && r.iterations <= 4;
  std::cout << (ok ? "PASS " : "FAIL ") << dim << "D column under its own weight: max |σ_yy − exact| / ρgH = "
            << stress_error << " (tolerance " << stress_tolerance << "), top displacement error " << top_error
            << " (tolerance " << displacement_tolerance << "), " << r.iterations << " Newton iterations (at most 4)" << std::endl;
  return ok;
}

int
main(int argc, char **argv)
{
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  NeoHooke                                 model;
  bool                                     ok = check<2>(model);
  ok                                          = check<3>(model) && ok;
  return ok ? 0 : 1;
}
