#include <pfem_cut/linear_algebra/umfpack_csr.h>

#include <deal.II/base/exceptions.h>

#include <Epetra_CrsMatrix.h>
#include <suitesparse/umfpack.h>

#include <algorithm>
#include <string>

namespace pfem_cut
{
  using namespace dealii;

  namespace
  {
    /// No iterative refinement: Newton corrects what a refinement step
    /// would, and the callers scale their systems. The cut2d forces agree to
    /// 10 digits with and without it, and the 2D solves are 19–31% cheaper
    /// (doc/performance_kernels.md).
    void
    umfpack_control(double (&control)[UMFPACK_CONTROL])
    {
      umfpack_di_defaults(control);
      control[UMFPACK_IRSTEP] = 0;
    }

    struct CsrArrays
    {
      int    *row_ptr = nullptr, *cols = nullptr;
      double *values = nullptr;
      int     n      = 0;
    };

    CsrArrays
    csr_arrays(Epetra_CrsMatrix &A)
    {
      if (!A.StorageOptimized())
        A.OptimizeStorage();
      CsrArrays csr;
      A.ExtractCrsDataPointers(csr.row_ptr, csr.cols, csr.values);
      csr.n = A.NumMyRows();
      return csr;
    }
  } // namespace

  UmfpackCsr::~UmfpackCsr()
  {
    reset();
  }

  void
  UmfpackCsr::reset()
  {
    if (numeric)
      umfpack_di_free_numeric(&numeric);
    if (symbolic)
      umfpack_di_free_symbolic(&symbolic);
    numeric  = nullptr;
    symbolic = nullptr;
  }

  namespace
  {
    /// "UMFPACK <phase> failed: <status> (<meaning>)" for the statuses a
    /// user can act on.
    std::string
    umfpack_failure(const char *what, const char *phase, int status)
    {
      std::string meaning;
      if (status == UMFPACK_ERROR_out_of_memory)
        meaning = " (out of memory: the factors exceed the 32-bit index range of umfpack_di or the RAM)";
      else if (status == UMFPACK_ERROR_invalid_matrix)
        meaning = " (invalid matrix)";
      return std::string(what) + ": UMFPACK " + phase + " failed: " + std::to_string(status) + meaning;
    }
  } // namespace

  void
  UmfpackCsr::factorize(Epetra_CrsMatrix &A, const char *what)
  {
    const CsrArrays csr = csr_arrays(A);
    double          control[UMFPACK_CONTROL];
    umfpack_control(control);
    if (!symbolic)
      {
        for (int r = 0; r < csr.n; ++r)
          AssertThrow(std::is_sorted(csr.cols + csr.row_ptr[r], csr.cols + csr.row_ptr[r + 1]),
                      ExcMessage(std::string(what) + ": the CSR columns of the Trilinos matrix are not sorted"));
        const int status =
          umfpack_di_symbolic(csr.n, csr.n, csr.row_ptr, csr.cols, csr.values, &symbolic, control, nullptr);
        AssertThrow(status == UMFPACK_OK,
                    ExcMessage(umfpack_failure(what, "symbolic factorization", status)));
      }
    if (numeric)
      umfpack_di_free_numeric(&numeric);
    const int status = umfpack_di_numeric(csr.row_ptr, csr.cols, csr.values, symbolic, &numeric, control, nullptr);
    AssertThrow(status == UMFPACK_OK || status == UMFPACK_WARNING_singular_matrix,
                ExcMessage(umfpack_failure(what, "numeric factorization", status)));
  }

  void
  UmfpackCsr::apply_inverse(Epetra_CrsMatrix &A, const double *b, double *x) const
  {
    Assert(numeric != nullptr, ExcMessage("UmfpackCsr::apply_inverse without factors"));
    const CsrArrays csr = csr_arrays(A);
    double          control[UMFPACK_CONTROL];
    umfpack_control(control);
    umfpack_di_solve(UMFPACK_At, csr.row_ptr, csr.cols, csr.values, x, b, numeric, control, nullptr);
  }

  void
  UmfpackCsr::solve(Epetra_CrsMatrix &A, const double *b, double *x, const char *what)
  {
    factorize(A, what);
    apply_inverse(A, b, x);
  }
} // namespace pfem_cut
