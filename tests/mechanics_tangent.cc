// The assembled Newton tangent of the mixed u–p problem (material, geometric,
// pressure coupling, PPP) equals a finite-difference derivative of the
// assembled residual, in 2D and 3D, for an elastic-plastic J2/Johnson–Cook
// block in the middle of a compression step (after 1 Newton iteration);
// and the same with a body force ρb, whose term −∫N ρb dV_{n+1} =
// −det f ∫N ρb dV_n depends on Δu through det f (∂ det f = det f ∇_{x_{n+1}}·δu).
// ρb = 1e11 N/m³ makes that derivative of the order ρb h / μ of the
// stiffness terms: a tangent without it is off by 1.2e-4 (2D) and 1.6e-4
// (3D), far above the tolerance of 1e-6.
#include <pfem_cut/constitutive/j2_plasticity.h>
#include <pfem_cut/geometry/initial_geometry.h>
#include <pfem_cut/mechanics/mixed_mechanics.h>

#include <deal.II/base/mpi.h>

#include <iostream>

#include "pfem_test_utils.h"

using namespace pfem_cut;

template <int dim>
bool
check(const ConstitutiveModel &model, const std::string &label, double body_force = 0.0)
{
  std::vector<double> upper(dim, 1e-3);
  upper[0] = 2e-3; // not a cube: a non-trivial pressure field
  const GeometryParameters g = GeometryParameters::box(std::vector<double>(dim, 0.0), upper, std::vector<unsigned int>(dim, 3));
  const SimplexMesh<dim> mesh = make_initial_mesh<dim>(g);
  Triangulation<dim>     tria;
  build_triangulation(mesh, tria);

  SolverParameters converge, one_iteration;
  one_iteration.max_iterations = 1;
  MixedMechanics<dim> mech(model, converge), probe(model, one_iteration);
  mech.setup(tria);

  // Compression with a clamped (not frictionless) base: inhomogeneous.
  MechanicalBoundaryConditions<dim> bc = pfem_test::clamped_compression<dim>(1.0);
  bc.body_force[1]                     = -body_force;
  const double dt = 2e-5;
  double       t  = 0;
  for (unsigned int s = 0; s < 3; ++s, t += dt)
    {
      const NewtonReport r = mech.solve_step(t, dt, bc);
      if (!r.converged)
        {
          std::cout << "FAIL " << label << ": " << r.failure << std::endl;
          return false;
        }
      mech.commit();
    }
  // Mid-step iterate: copy the committed state into the probe solver.
  probe.setup(tria);
  probe.states() = mech.states();
  probe.vertex_pressure() = mech.vertex_pressure();
  probe.solve_step(t, dt, bc);
  double xi_max = 0;
  for (const auto &s : probe.states())
    xi_max = std::max(xi_max, s.xi);
  const double err = probe.tangent_check(t, dt, bc, nullptr, 1e-6);
  const bool   ok  = err < 1e-6 && xi_max > 0;
  std::cout << (ok ? "PASS " : "FAIL ") << label << ": max ξ = " << xi_max
            << ", |K v − FD| / |K v| = " << err << " (tolerance 1e-6)" << std::endl;
  return ok;
}

int
main(int argc, char **argv)
{
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  ElasticConstants                         e;
  JohnsonCookHardening::Constants          jc{860e6, 683e6, 0.47, 0.035, 1.0, 1.0, 293.15, 1793.0};
  J2Plasticity model(e, std::make_unique<JohnsonCookHardening>(jc));
  bool         ok = check<2>(model, "2D J2 Johnson-Cook");
  ok            = check<3>(model, "3D J2 Johnson-Cook") && ok;
  ok            = check<2>(model, "2D J2 Johnson-Cook, body force", 1e11) && ok;
  ok            = check<3>(model, "3D J2 Johnson-Cook, body force", 1e11) && ok;
  return ok ? 0 : 1;
}
