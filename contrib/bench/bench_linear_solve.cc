// Kernel 3 of doc/performance.md, "Hand-written kernels against the library":
// the direct solve of the u–p Newton tangent. The project's UmfpackCsr
// (linear_algebra/umfpack_csr.h: UMFPACK on the Trilinos CSR arrays, no
// copy, no iterative refinement, symbolic factorization kept per mesh)
// against deal.II's TrilinosWrappers::SolverDirect with Amesos_Klu and
// Amesos_Mumps (this Trilinos has no Amesos_Umfpack), against deal.II's
// SparseDirectUMFPACK on a copy into a deal.II SparseMatrix, and UMFPACK with and
// without iterative refinement (UMFPACK_IRSTEP = 2, the default, and 0).
//
// The matrix is the real tangent: MixedMechanics assembles it for an
// elastic–plastic J2/Johnson–Cook block compressed between a clamped base
// and a moving top (as tests/mechanics_tangent.cc) on the project's box
// mesh, after two converged steps; it is scaled as newton_solver.cc scales it
// (D^{-1/2} K D^{-1/2}); MixedMechanics::system_matrix() gives it. Single
// thread:
//   DEAL_II_NUM_THREADS=1 OMP_NUM_THREADS=1 taskset -c 1 ./build/contrib/bench/bench_linear_solve
#include <pfem_cut/base/newton_report.h>
#include <pfem_cut/constitutive/constitutive_model.h>
#include <pfem_cut/constitutive/j2_plasticity.h>
#include <pfem_cut/linear_algebra/lu_reuse_solver.h>
#include <pfem_cut/linear_algebra/p1_csr_layout.h>
#include <pfem_cut/linear_algebra/umfpack_csr.h>
#include <pfem_cut/mechanics/boundary_conditions.h>

#include <deal.II/base/index_set.h>
#include <deal.II/base/mpi.h>
#include <deal.II/base/parameter_handler.h>
#include <deal.II/base/quadrature_lib.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/fe/fe_system.h>
#include <deal.II/fe/mapping_fe.h>
#include <deal.II/grid/tria.h>
#include <deal.II/lac/affine_constraints.h>
#include <deal.II/lac/dynamic_sparsity_pattern.h>
#include <deal.II/lac/sparse_direct.h>
#include <deal.II/lac/sparse_matrix.h>
#include <deal.II/lac/sparsity_pattern.h>
#include <deal.II/lac/solver_control.h>
#include <deal.II/lac/trilinos_solver.h>
#include <deal.II/lac/trilinos_sparse_matrix.h>
#include <deal.II/lac/trilinos_vector.h>
#include <deal.II/lac/vector.h>

#include <Epetra_CrsMatrix.h>
#include <Epetra_Vector.h>
#include <suitesparse/umfpack.h>

#include <array>
#include <cmath>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <pfem_cut/linear_algebra/diagonal_scaling.h>
#include <pfem_cut/mechanics/mixed_mechanics.h>

#include "bench_common.h"

using namespace pfem_bench;

namespace
{
  /// The scaled tangent of a compressed J2 block after two steps.
  template <int dim>
  void
  make_tangent(const std::vector<unsigned int> &n, TrilinosWrappers::SparseMatrix &K, std::string &what)
  {
    Triangulation<dim> tria;
    make_box(tria, n, dim == 2 ? std::vector<double>{3.7e-3, 1.8e-3} : std::vector<double>(dim, 1e-3));
    ElasticConstants                e;
    JohnsonCookHardening::Constants jc{860e6, 683e6, 0.47, 0.035, 1.0, 1.0, 293.15, 1793.0};
    J2Plasticity                    model(e, std::make_unique<JohnsonCookHardening>(jc));
    SolverParameters                parameters;
    parameters.threads = 1;
    MixedMechanics<dim> mech(model, parameters);
    mech.setup(tria);
    MechanicalBoundaryConditions<dim> bc;
    std::array<bool, dim>             all, y_only{};
    all.fill(true);
    y_only[1]   = true;
    bc.fixed[2] = all;
    Tensor<1, dim> v;
    v[1]           = -1.0;
    bc.velocity[3] = {y_only, v};
    const double dt = 2e-5;
    for (unsigned int s = 0; s < 2; ++s)
      {
        const NewtonReport r = mech.solve_step(s * dt, dt, bc);
        AssertThrow(r.converged, ExcMessage("bench_linear_solve: the compression step failed"));
        mech.commit();
      }
    double xi_max = 0;
    for (const auto &s : mech.states())
      xi_max = std::max(xi_max, s.xi);
    K.copy_from(mech.system_matrix());
    Epetra_CrsMatrix &A = const_cast<Epetra_CrsMatrix &>(K.trilinos_matrix());
    scale_symmetrically(A);
    if (!A.StorageOptimized())
      A.OptimizeStorage();
    what = describe(tria) + ", " + std::to_string(K.m()) + " DoFs, " + std::to_string(K.n_nonzero_elements()) +
           " nonzeros, max plastic strain " + std::to_string(xi_max);
  }

  double
  relative_residual(Epetra_CrsMatrix &A, const double *x, const double *b)
  {
    return csr_relative_residual(A, x, b);
  }

  /// UMFPACK on the CSR arrays as UmfpackCsr calls it, with `irstep`
  /// refinement steps: median times of numeric and of solve (symbolic once).
  void
  umfpack_refinement(Epetra_CrsMatrix &A, const double *b, double *x, int irstep, unsigned int repeats,
                     double &t_numeric, double &t_solve)
  {
    int    *row_ptr = nullptr, *cols = nullptr;
    double *values  = nullptr;
    A.ExtractCrsDataPointers(row_ptr, cols, values);
    const int n = A.NumMyRows();
    double    control[UMFPACK_CONTROL];
    umfpack_di_defaults(control);
    control[UMFPACK_IRSTEP] = irstep;
    void *symbolic = nullptr, *numeric = nullptr;
    umfpack_di_symbolic(n, n, row_ptr, cols, values, &symbolic, control, nullptr);
    t_numeric = median_seconds(repeats, [&] {
      if (numeric)
        umfpack_di_free_numeric(&numeric);
      umfpack_di_numeric(row_ptr, cols, values, symbolic, &numeric, control, nullptr);
    });
    t_solve = median_seconds(
      repeats, [&] { umfpack_di_solve(UMFPACK_At, row_ptr, cols, values, x, b, numeric, control, nullptr); });
    umfpack_di_free_numeric(&numeric);
    umfpack_di_free_symbolic(&symbolic);
  }

  /// UMFPACK's fill-reducing strategy and ordering on the same matrix: the
  /// factor's entries and flops (UMFPACK's own counts, independent of the
  /// machine's load) and the median time of the numeric factorization.
  void
  umfpack_orderings(Epetra_CrsMatrix &A, const double *b, double *x, unsigned int repeats)
  {
    int    *row_ptr = nullptr, *cols = nullptr;
    double *values  = nullptr;
    A.ExtractCrsDataPointers(row_ptr, cols, values);
    const int n = A.NumMyRows();
    struct Choice
    {
      const char *name;
      int         strategy, ordering;
    };
    const Choice choices[] = {{"auto strategy, AMD/COLAMD (default)", UMFPACK_STRATEGY_AUTO, UMFPACK_ORDERING_AMD},
                              {"symmetric strategy, AMD", UMFPACK_STRATEGY_SYMMETRIC, UMFPACK_ORDERING_AMD},
                              {"symmetric strategy, METIS", UMFPACK_STRATEGY_SYMMETRIC, UMFPACK_ORDERING_METIS},
                              {"unsymmetric strategy, COLAMD", UMFPACK_STRATEGY_UNSYMMETRIC, UMFPACK_ORDERING_AMD},
                              {"unsymmetric strategy, METIS", UMFPACK_STRATEGY_UNSYMMETRIC, UMFPACK_ORDERING_METIS}};
    std::printf(" UMFPACK strategy and ordering (numeric factorization, IRSTEP = 0):\n");
    for (const Choice &c : choices)
      {
        double control[UMFPACK_CONTROL], info[UMFPACK_INFO];
        umfpack_di_defaults(control);
        control[UMFPACK_IRSTEP]   = 0;
        control[UMFPACK_STRATEGY] = c.strategy;
        control[UMFPACK_ORDERING] = c.ordering;
        void        *symbolic = nullptr, *numeric = nullptr;
        const double t_symbolic = median_seconds(repeats, [&] {
          if (symbolic)
            umfpack_di_free_symbolic(&symbolic);
          umfpack_di_symbolic(n, n, row_ptr, cols, values, &symbolic, control, nullptr);
        });
        const double t = median_seconds(repeats, [&] {
          if (numeric)
            umfpack_di_free_numeric(&numeric);
          umfpack_di_numeric(row_ptr, cols, values, symbolic, &numeric, control, info);
        });
        umfpack_di_solve(UMFPACK_At, row_ptr, cols, values, x, b, numeric, control, nullptr);
        std::printf("  %-40s symbolic %8.2f ms  numeric %8.2f ms  L+U %9.0f entries  %10.3e flops  residual %.1e\n",
                    c.name, 1e3 * t_symbolic, 1e3 * t,
                    info[UMFPACK_LNZ] + info[UMFPACK_UNZ], info[UMFPACK_FLOPS], relative_residual(A, x, b));
        umfpack_di_free_numeric(&numeric);
        umfpack_di_free_symbolic(&symbolic);
      }
  }

  template <int dim>
  void
  run(const std::vector<unsigned int> &n, unsigned int repeats, unsigned int klu_repeats)
  {
    TrilinosWrappers::SparseMatrix K;
    std::string                    what;
    make_tangent<dim>(n, K, what);
    std::printf("%s\n", what.c_str());
    Epetra_CrsMatrix &A = const_cast<Epetra_CrsMatrix &>(K.trilinos_matrix());
    const unsigned int nd = K.m();
    const IndexSet     all = complete_index_set(nd);
    TrilinosWrappers::MPI::Vector xv(all, MPI_COMM_SELF), bv(all, MPI_COMM_SELF);
    for (unsigned int i = 0; i < nd; ++i)
      bv[i] = std::sin(0.37 * i) + 0.5;
    const double *b = &(*bv.trilinos_vector()(0))[0];
    double       *x = &(*xv.trilinos_vector()(0))[0];

    // Production: symbolic + numeric + solve (first solve on a mesh), and
    // numeric + solve (every further Newton iteration on it).
    UmfpackCsr   umfpack;
    const double t_first = median_seconds(repeats, [&] {
      umfpack.reset();
      umfpack.solve(A, b, x, "bench");
    });
    const double t_again = median_seconds(repeats, [&] { umfpack.solve(A, b, x, "bench"); });
    const double res_umf = relative_residual(A, x, b);
    std::printf(" factorization + solve (ratio to UmfpackCsr with its symbolic factorization):\n");
    report("UmfpackCsr: symbolic + numeric + solve", t_first, repeats, t_first);
    report("UmfpackCsr: numeric + solve (symbolic kept)", t_again, repeats, t_first);

    for (const char *package : {"Amesos_Mumps", "Amesos_Klu"})
      {
        const bool         klu = std::string(package) == "Amesos_Klu";
        const unsigned int k   = klu ? klu_repeats : repeats;
        if (k == 0)
          {
            std::printf("  %-52s skipped (too slow at this size)\n", (std::string("SolverDirect ") + package + ":").c_str());
            continue;
          }
        // A new solver per solve, as newton_solver.cc does (reusing one
        // SolverDirect crashes in Amesos_Mumps::Destroy).
        const double t = median_seconds(k, [&] {
          SolverControl                  control(1, 0);
          TrilinosWrappers::SolverDirect solver(control,
                                                TrilinosWrappers::SolverDirect::AdditionalData(false, package));
          solver.solve(K, xv, bv);
        });
        report(std::string("SolverDirect ") + package + " (factorize + solve)", t, k, t_first);
        std::printf("  %-52s %.1e (UmfpackCsr: %.1e)\n", "  relative residual |Ax-b|/|b|:", relative_residual(A, x, b),
                    res_umf);
      }

    // deal.II's own UMFPACK wrapper needs a deal.II SparseMatrix: a copy of
    // the Trilinos matrix per solve (the pattern once per mesh, not timed).
    {
      int    *row_ptr = nullptr, *cols = nullptr;
      double *values  = nullptr;
      A.ExtractCrsDataPointers(row_ptr, cols, values);
      DynamicSparsityPattern dsp(nd, nd);
      for (unsigned int r = 0; r < nd; ++r)
        for (int k = row_ptr[r]; k < row_ptr[r + 1]; ++k)
          dsp.add(r, cols[k]);
      SparsityPattern sparsity;
      sparsity.copy_from(dsp);
      SparseMatrix<double> M(sparsity);
      Vector<double>       xd(nd), bd(nd);
      for (unsigned int i = 0; i < nd; ++i)
        bd[i] = b[i];
      const double t_copy = median_seconds(repeats, [&] { M.copy_from(K); });
      const double t_umf  = median_seconds(repeats, [&] {
        M.copy_from(K);
        SparseDirectUMFPACK direct;
        direct.initialize(M);
        direct.vmult(xd, bd);
      });
      report("deal.II SparseMatrix::copy_from(Trilinos matrix)", t_copy, repeats, t_first);
      report("deal.II copy + SparseDirectUMFPACK (factorize + solve)", t_umf, repeats, t_first);
      std::printf("  %-52s %.1e\n", "  relative residual |Ax-b|/|b|:", relative_residual(A, xd.begin(), b));
    }

    double num0, sol0, num2, sol2;
    umfpack_refinement(A, b, x, 0, repeats, num0, sol0);
    const double res0 = relative_residual(A, x, b);
    umfpack_refinement(A, b, x, 2, repeats, num2, sol2);
    const double res2 = relative_residual(A, x, b);
    std::printf(" UMFPACK iterative refinement (ratio to IRSTEP = 0, numeric + solve):\n");
    report("IRSTEP = 0: numeric", num0, repeats, num0 + sol0);
    report("IRSTEP = 0: solve", sol0, repeats, num0 + sol0);
    report("IRSTEP = 2 (default): numeric", num2, repeats, num0 + sol0);
    report("IRSTEP = 2 (default): solve", sol2, repeats, num0 + sol0);
    report("IRSTEP = 2 (default): numeric + solve", num2 + sol2, repeats, num0 + sol0);
    std::printf("  relative residual: %.1e (IRSTEP 0), %.1e (IRSTEP 2)\n", res0, res2);
    umfpack_orderings(A, b, x, repeats);
    std::printf("\n");
  }
} // namespace

int
main(int argc, char **argv)
{
  Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  std::printf("bench_linear_solve: direct solve of the scaled u-p Newton tangent\n");
  run<2>({49, 24}, 11, 3);
  run<2>({98, 48}, 7, 3);
  run<3>({10, 10, 10}, 5, 3);
  run<3>({14, 14, 14}, 3, argc > 1 ? std::atoi(argv[1]) : 1);
}
