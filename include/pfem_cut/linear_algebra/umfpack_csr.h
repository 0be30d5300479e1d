#pragma once

class Epetra_CrsMatrix;

namespace pfem_cut
{
  /**
   * UMFPACK on the CSR arrays of a (serial) Trilinos matrix, without a copy:
   * CSR of A is CSC of Aᵀ, so it solves with UMFPACK_At. The symbolic
   * factorization depends only on the sparsity pattern and is kept until
   * reset() (call it whenever the pattern changes, i.e. after every remesh);
   * the numeric factorization is made on every solve().
   *
   * Measured on a 14,400-DoF 2D u–p matrix: 0.08 s per factorization, against
   * 0.14 s for Amesos_Mumps and 4–7 s for Amesos_Klu; copying a Trilinos
   * matrix row by row costs over 1 s, hence no copy.
   */
  class UmfpackCsr
  {
  public:
    UmfpackCsr() = default;
    ~UmfpackCsr();
    UmfpackCsr(const UmfpackCsr &)            = delete;
    UmfpackCsr &operator=(const UmfpackCsr &) = delete;

    /// Forget the symbolic factorization (new sparsity pattern).
    void reset();

    /**
     * Solves A x = b. The columns of every CSR row must be sorted (checked
     * once per pattern); A must be square, with its storage optimized.
     * `what` names the system in error messages.
     */
    void solve(Epetra_CrsMatrix &A, const double *b, double *x, const char *what);

  private:
    void *symbolic = nullptr;
  };
} // namespace pfem_cut
