#pragma once

#include <pfem_cut/linear_algebra/umfpack_csr.h>

#include <deal.II/lac/vector.h>

class Epetra_CrsMatrix;

namespace pfem_cut
{
  /// |A x − b| / |b| on the CSR arrays of a serial Epetra matrix: the
  /// measure LuReuseSolver's GMRES stops on.
  double
  csr_relative_residual(Epetra_CrsMatrix &A, const double *x, const double *b);

  /**
   * Newton's linear solve A x = b on one sparsity pattern, refactorizing
   * only where that pays. The LU factors of an earlier tangent of the same
   * mesh (UmfpackCsr) right-precondition GMRES on the new tangent, solved
   * to |A x − b| ≤ η |b|; where GMRES needs more than `max_iterations`, A
   * itself is factorized, solved directly, and its factors kept for the
   * next solve.
   *
   * Why it pays: in 2D a factorization costs some 30 triangular solves
   * with its factors (doc/performance_kernels.md), and between Newton
   * iterations of one step the tangent changes by the plastic state and the
   * contact set only, a small or low-rank change, which GMRES resolves in
   * a few iterations. η comes from Newton (inexact Newton: η proportional
   * to the current nonlinear residual keeps the quadratic rate).
   */
  class LuReuseSolver
  {
  public:
    /// Counts since construction.
    struct Statistics
    {
      unsigned int factorizations   = 0;
      unsigned int reused_solves    = 0;
      unsigned int gmres_iterations = 0;
      /// Solves where GMRES did not reach η and A was factorized after all.
      unsigned int rejected_reuses = 0;
    };

    /// Forget the factors (new sparsity pattern).
    void reset() { lu.reset(); }

    /**
     * Solves A x = b: by GMRES on the kept factors if there are any and
     * `max_iterations` > 0, else (or if that fails) by a new factorization.
     * A must have sorted CSR columns and optimized storage; `what` names
     * the system in error messages.
     */
    void solve(Epetra_CrsMatrix &A, const double *b, double *x, double tolerance, unsigned int max_iterations,
               const char *what);

    const Statistics &statistics() const { return counts; }
    /// For a restart from a checkpoint.
    void set_statistics(const Statistics &s) { counts = s; }

  private:
    /// GMRES on the kept factors; whether it reached the tolerance.
    bool gmres_on_kept_factors(Epetra_CrsMatrix &A, const double *b, double *x, double tolerance,
                               unsigned int max_iterations);

    UmfpackCsr             lu;
    Statistics             counts;
    dealii::Vector<double> rhs, solution;
  };
} // namespace pfem_cut
