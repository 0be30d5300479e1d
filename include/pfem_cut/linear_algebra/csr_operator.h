#pragma once

#include <deal.II/lac/vector.h>

#include <Epetra_CrsMatrix.h>

namespace pfem_cut
{
  /// y = A x for the first `n_rows` rows of CSR arrays.
  inline void
  csr_vmult(const int *row_ptr, const int *cols, const double *values, unsigned int n_rows, const double *x,
            double *y)
  {
    for (unsigned int r = 0; r < n_rows; ++r)
      {
        double s = 0;
        for (int k = row_ptr[r]; k < row_ptr[r + 1]; ++k)
          s += values[k] * x[cols[k]];
        y[r] = s;
      }
  }

  /// y = A x on the CSR arrays of a serial Epetra matrix (storage
  /// optimized), as the operator of deal.II's Krylov solvers.
  struct CsrOperator
  {
    Epetra_CrsMatrix &A;
    int              *row_ptr = nullptr, *cols = nullptr;
    double           *values  = nullptr;

    explicit CsrOperator(Epetra_CrsMatrix &matrix)
      : A(matrix)
    {
      A.ExtractCrsDataPointers(row_ptr, cols, values);
    }

    void
    vmult(dealii::Vector<double> &y, const dealii::Vector<double> &x) const
    {
      csr_vmult(row_ptr, cols, values, A.NumMyRows(), x.begin(), y.begin());
    }
  };
} // namespace pfem_cut
