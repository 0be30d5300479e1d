#pragma once

class Epetra_CrsMatrix;

namespace pfem_cut
{
  /**
   * UMFPACK on the CSR arrays of a (serial) Trilinos matrix, without a copy:
   * CSR of A is CSC of Aᵀ, so it solves with UMFPACK_At. The symbolic
   * factorization depends only on the sparsity pattern and is kept until
   * reset() (call it whenever the pattern changes, i.e. after every remesh);
   * the numeric factorization is made by factorize() (and solve()) and kept
   * until the next one, so that apply_inverse() can use the factors of an
   * earlier matrix of the same pattern (LuReuseSolver).
   *
   * Measured on a 14,553-DoF 2D u–p tangent (doc/performance_kernels.md):
   * 51 ms per factorization and solve, against 2.0× that for Amesos_Mumps,
   * Amesos_Klu and deal.II's SparseDirectUMFPACK on a copy (the copy alone
   * 22 ms), hence the 2D default. In 3D Amesos_Mumps is faster (0.64× at
   * 13,500 DoFs): there the `direct` solver is the better choice.
   */
  class UmfpackCsr
  {
  public:
    UmfpackCsr() = default;
    ~UmfpackCsr();
    UmfpackCsr(const UmfpackCsr &)            = delete;
    UmfpackCsr &operator=(const UmfpackCsr &) = delete;

    /// Forget the symbolic and numeric factorizations (new sparsity pattern).
    void reset();

    /**
     * LU-factorizes A and keeps the factors. The columns of every CSR row
     * must be sorted (checked once per pattern); A must be square, with its
     * storage optimized. `what` names the system in error messages.
     */
    void factorize(Epetra_CrsMatrix &A, const char *what);

    /// Whether factorize() has run since the last reset().
    bool has_factors() const { return numeric != nullptr; }

    /**
     * x = (LU)⁻¹ b with the kept factors. A is the matrix the factors were
     * made of or a later one of the same pattern: UMFPACK reads only its
     * index arrays (there is no iterative refinement).
     */
    void apply_inverse(Epetra_CrsMatrix &A, const double *b, double *x) const;

    /// factorize(A), then x = A⁻¹ b.
    void solve(Epetra_CrsMatrix &A, const double *b, double *x, const char *what);

  private:
    void *symbolic = nullptr;
    void *numeric  = nullptr;
  };
} // namespace pfem_cut
