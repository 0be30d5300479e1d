// BlockSaddlePointSolver (linear_algebra/block_saddle_point_solver.h), the
// 'amg' linear solver: GMRES with the block-triangular preconditioner (AMG on
// the displacement block with rigid-body modes, AMG on the diagonal Schur
// complement). On the real scaled u–p tangent of an elastic–plastic J2 /
// Johnson–Cook block compressed between a clamped base and a moving top
// (2D: 40×20 squares in 2 triangles; 3D: 10×5×5 cubes in 6 tetrahedra),
// after three converged steps, checks:
//  * a solve reaches the requested |Kx − b| ≤ 1e-8 |b| and agrees with
//    UMFPACK's solution to 1e-6 (the condition number of the scaled
//    tangent, some 1e3–1e4, times the tolerance), within iteration bounds
//    set between the counts measured once with and without the
//    B diag(A)⁻¹Bᵀ part of the Schur approximation (without it: the
//    pressure block C alone; not run here). For this random right-hand
//    side, with / without: ν = 0.3: 47 / 59 (2D), 35 / 56 (3D); ν = 0.4999,
//    where the Schur complement is mostly that part: 62 / 150 (2D),
//    38 / 90 (3D). Bounds: 54, 45, 80, 50;
//  * a 2% change of the diagonal (the next Newton iterate's tangent) is
//    solved on the kept hierarchies, in at most 10 iterations more than the
//    fresh solve (measured 0–3), to the same residual;
//  * reset() (a new pattern) builds new hierarchies;
//  * a solve that cannot reach the tolerance in its iteration limit
//    returns false and is counted as a failure (the caller factorizes);
//  * 'auto' (effective_linear_solver): UMFPACK in 2D at any size, in 3D up
//    to 4,000 particles, amg above; an explicit choice stays.
#include <pfem_cut/constitutive/j2_plasticity.h>
#include <pfem_cut/geometry/initial_geometry.h>
#include <pfem_cut/linear_algebra/block_saddle_point_solver.h>
#include <pfem_cut/linear_algebra/diagonal_scaling.h>
#include <pfem_cut/linear_algebra/lu_reuse_solver.h>
#include <pfem_cut/linear_algebra/umfpack_csr.h>
#include <pfem_cut/mechanics/mixed_mechanics.h>

#include <deal.II/base/mpi.h>

#include <cmath>
#include <string>
#include <tuple>
#include <vector>

#include "pfem_test_utils.h"
#include "test_checks.h"

using namespace pfem_cut;
using test_checks::check;

namespace
{
  template <int dim>
  void
  run(const ConstitutiveModel &model, const std::string &label, unsigned int max_fresh_iterations)
  {
    const std::string        tag = std::to_string(dim) + "D, " + label + ": ";
    std::vector<double>      upper(dim, 1e-3);
    std::vector<unsigned int> n(dim, 5);
    upper[0] = 2e-3;
    n[0]     = 10;
    if (dim == 2)
      n = {40, 20};
    const SimplexMesh<dim> mesh = make_initial_mesh<dim>(GeometryParameters::box(std::vector<double>(dim, 0.0), upper, n));
    Triangulation<dim>     tria;
    build_triangulation(mesh, tria);

    SolverParameters parameters;
    parameters.threads = 1;
    MixedMechanics<dim> mech(model, parameters);
    mech.setup(tria);
    const MechanicalBoundaryConditions<dim> bc = pfem_test::clamped_compression<dim>(1.0);
    const double                            dt = 2e-5;
    for (unsigned int s = 0; s < 3; ++s)
      {
        const NewtonReport r = mech.solve_step(s * dt, dt, bc);
        check(r.converged, tag + "compression step converged", s, s, 0);
        mech.commit();
      }
    double xi_max = 0;
    for (const auto &s : mech.states())
      xi_max = std::max(xi_max, s.xi);
    check(xi_max > 1e-3, tag + "the block is plastic: max xi > 1e-3", xi_max, 1e-3, 0);

    TrilinosWrappers::SparseMatrix K;
    K.copy_from(mech.system_matrix());
    Epetra_CrsMatrix &A = const_cast<Epetra_CrsMatrix &>(K.trilinos_matrix());
    const Epetra_Vector scaling = scale_symmetrically(A);
    if (!A.StorageOptimized())
      A.OptimizeStorage();

    const unsigned int  n_dofs = K.m();
    std::vector<double>       b(n_dofs), x(n_dofs), x_lu(n_dofs);
    test_checks::PseudoRandom rnd(7);
    for (double &v : b)
      v = rnd();

    UmfpackCsr lu;
    lu.solve(A, b.data(), x_lu.data(), "test");

    BlockSaddlePointSolver solver;
    const auto            &s = solver.statistics();
    solver.set_vertex_layout<dim>(mech.vertex_dofs(), tria.get_vertices(), tria.get_used_vertices(), n_dofs);
    const bool ok = solver.solve(A, scaling, b.data(), x.data(), 1e-8, 200, true);
    const unsigned int fresh = s.iterations;
    check(ok && s.setups == 1, tag + "fresh solve converged, one setup", s.setups, 1, 0);
    check(fresh <= max_fresh_iterations, tag + "fresh solve: GMRES iterations", fresh, max_fresh_iterations, 0);
    const double r = csr_relative_residual(A, x.data(), b.data());
    check(r <= 1e-8, tag + "fresh solve: |Kx-b|/|b| <= 1e-8", r, 0, 1e-8);
    double d2 = 0, x2 = 0;
    for (unsigned int i = 0; i < n_dofs; ++i)
      d2 += std::pow(x[i] - x_lu[i], 2), x2 += x_lu[i] * x_lu[i];
    check(std::sqrt(d2 / x2) <= 1e-6, tag + "fresh solve: |x - x_umfpack|/|x_umfpack| <= 1e-6",
          std::sqrt(d2 / x2), 0, 1e-6);

    // The next Newton iterate's tangent: 2% on the diagonal.
    int    *row_ptr, *cols;
    double *values;
    A.ExtractCrsDataPointers(row_ptr, cols, values);
    for (unsigned int i = 0; i < n_dofs; ++i)
      for (int k = row_ptr[i]; k < row_ptr[i + 1]; ++k)
        if (cols[k] == int(i))
          values[k] *= 1.0 + 0.04 * rnd();
    const bool ok_kept = solver.solve(A, scaling, b.data(), x.data(), 1e-8, 200, true);
    check(ok_kept && s.reused_solves == 1 && s.setups == 1, tag + "2% diagonal change: solved on kept hierarchies",
          s.reused_solves, 1, 0);
    check(s.iterations - fresh <= fresh + 10, tag + "kept hierarchies: iterations <= fresh + 10",
          s.iterations - fresh, fresh + 10, 0);
    const double r_kept = csr_relative_residual(A, x.data(), b.data());
    check(r_kept <= 1e-8, tag + "kept hierarchies: |Kx-b|/|b| <= 1e-8", r_kept, 0, 1e-8);

    solver.reset();
    solver.solve(A, scaling, b.data(), x.data(), 1e-8, 200, true);
    check(s.setups == 2, tag + "after reset(): new hierarchies", s.setups, 2, 0);

    solver.reset();
    const bool ok_short = solver.solve(A, scaling, b.data(), x.data(), 1e-12, 2, true);
    check(!ok_short && s.failures == 1, tag + "2 iterations for 1e-12: reported as failed", s.failures, 1, 0);
  }
} // namespace

int
main(int argc, char **argv)
{
  Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  ElasticConstants                e, e_incompressible;
  e_incompressible.nu = 0.4999;
  JohnsonCookHardening::Constants jc{860e6, 683e6, 0.47, 0.035, 1.0, 1.0, 293.15, 1793.0};
  J2Plasticity                    model(e, std::make_unique<JohnsonCookHardening>(jc));
  J2Plasticity model_incompressible(e_incompressible, std::make_unique<JohnsonCookHardening>(jc));
  run<2>(model, "nu 0.3", 54);
  run<3>(model, "nu 0.3", 45);
  run<2>(model_incompressible, "nu 0.4999", 80);
  run<3>(model_incompressible, "nu 0.4999", 50);
  for (const auto &[choice, dim, n, expected] :
       std::vector<std::tuple<std::string, unsigned int, std::size_t, std::string>>{
         {"auto", 2, 1000000, "umfpack"}, {"auto", 3, 4000, "umfpack"}, {"auto", 3, 4001, "amg"},
         {"direct", 3, 1000000, "direct"}, {"amg", 2, 100, "amg"}})
    check(effective_linear_solver(choice, dim, n) == expected,
          "'" + choice + "' in " + std::to_string(dim) + "D at " + std::to_string(n) + " particles: " + expected, n,
          n, 0);
  return test_checks::finish();
}
