#include <pfem_cut/linear_algebra/csr_operator.h>
#include <pfem_cut/linear_algebra/lu_reuse_solver.h>

#include <deal.II/lac/solver_control.h>
#include <deal.II/lac/solver_gmres.h>

#include <Epetra_CrsMatrix.h>

#include <algorithm>
#include <cmath>

namespace pfem_cut
{
  using namespace dealii;

  namespace
  {
    /// The kept LU factors of an earlier matrix as a preconditioner.
    struct KeptFactors
    {
      const UmfpackCsr &lu;
      Epetra_CrsMatrix &A;

      void
      vmult(Vector<double> &y, const Vector<double> &x) const
      {
        lu.apply_inverse(A, x.begin(), y.begin());
      }
    };
  } // namespace

  double
  csr_relative_residual(Epetra_CrsMatrix &A, const double *x, const double *b)
  {
    int    *row_ptr = nullptr, *cols = nullptr;
    double *values  = nullptr;
    A.ExtractCrsDataPointers(row_ptr, cols, values);
    double r2 = 0, b2 = 0;
    for (int i = 0; i < A.NumMyRows(); ++i)
      {
        double s = -b[i];
        for (int k = row_ptr[i]; k < row_ptr[i + 1]; ++k)
          s += values[k] * x[cols[k]];
        r2 += s * s;
        b2 += b[i] * b[i];
      }
    return std::sqrt(r2 / b2);
  }

  bool
  LuReuseSolver::gmres_on_kept_factors(Epetra_CrsMatrix &A, const double *b, double *x, double tolerance,
                                       unsigned int max_iterations)
  {
    const unsigned int n = A.NumMyRows();
    rhs.reinit(n, true);
    solution.reinit(n);
    std::copy(b, b + n, rhs.begin());
    // Right preconditioning: GMRES measures the true residual |A x − b|.
    SolverControl control(max_iterations, tolerance * rhs.l2_norm(), false, false);
    SolverGMRES<Vector<double>> gmres(control,
                                      SolverGMRES<Vector<double>>::AdditionalData(max_iterations + 2, true));
    try
      {
        gmres.solve(CsrOperator(A), solution, rhs, KeptFactors{lu, A});
      }
    catch (const SolverControl::NoConvergence &)
      {
        counts.gmres_iterations += control.last_step();
        ++counts.rejected_reuses;
        return false;
      }
    counts.gmres_iterations += control.last_step();
    ++counts.reused_solves;
    std::copy(solution.begin(), solution.end(), x);
    return true;
  }

  void
  LuReuseSolver::solve(Epetra_CrsMatrix &A, const double *b, double *x, double tolerance,
                       unsigned int max_iterations, const char *what)
  {
    if (!A.StorageOptimized())
      A.OptimizeStorage();
    if (lu.has_factors() && max_iterations > 0 && gmres_on_kept_factors(A, b, x, tolerance, max_iterations))
      return;
    lu.solve(A, b, x, what);
    ++counts.factorizations;
  }
} // namespace pfem_cut
