#include <pfem_cut/linear_algebra/umfpack_csr.h>

#include <deal.II/base/exceptions.h>

#include <Epetra_CrsMatrix.h>
#include <suitesparse/umfpack.h>

#include <algorithm>
#include <string>

namespace pfem_cut
{
  using namespace dealii;

  UmfpackCsr::~UmfpackCsr()
  {
    reset();
  }

  void
  UmfpackCsr::reset()
  {
    if (symbolic)
      umfpack_di_free_symbolic(&symbolic);
    symbolic = nullptr;
  }

  void
  UmfpackCsr::solve(Epetra_CrsMatrix &A, const double *b, double *x, const char *what)
  {
    if (!A.StorageOptimized())
      A.OptimizeStorage();
    int    *row_ptr = nullptr, *cols = nullptr;
    double *values  = nullptr;
    A.ExtractCrsDataPointers(row_ptr, cols, values);
    const int n = A.NumMyRows();
    // No iterative refinement: Newton corrects what a refinement step would,
    // and the callers scale their systems. The cut2d forces agree to 10
    // digits with and without it, and the 2D solves are 19–31% cheaper
    // (doc/performance_kernels.md).
    double control[UMFPACK_CONTROL];
    umfpack_di_defaults(control);
    control[UMFPACK_IRSTEP] = 0;
    if (!symbolic)
      {
        for (int r = 0; r < n; ++r)
          AssertThrow(std::is_sorted(cols + row_ptr[r], cols + row_ptr[r + 1]),
                      ExcMessage(std::string(what) + ": the CSR columns of the Trilinos matrix are not sorted"));
        const int status = umfpack_di_symbolic(n, n, row_ptr, cols, values, &symbolic, control, nullptr);
        AssertThrow(status == UMFPACK_OK,
                    ExcMessage(std::string(what) + ": UMFPACK symbolic factorization failed: " + std::to_string(status)));
      }
    void     *numeric = nullptr;
    const int status  = umfpack_di_numeric(row_ptr, cols, values, symbolic, &numeric, control, nullptr);
    AssertThrow(status == UMFPACK_OK || status == UMFPACK_WARNING_singular_matrix,
                ExcMessage(std::string(what) + ": UMFPACK numeric factorization failed: " + std::to_string(status)));
    umfpack_di_solve(UMFPACK_At, row_ptr, cols, values, x, b, numeric, control, nullptr);
    umfpack_di_free_numeric(&numeric);
  }
} // namespace pfem_cut
