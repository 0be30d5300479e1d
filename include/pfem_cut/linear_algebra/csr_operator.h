#pragma once

#include <deal.II/lac/vector.h>

#include <Epetra_CrsMatrix.h>

namespace pfem_cut
{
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
      const int n = A.NumMyRows();
      for (int r = 0; r < n; ++r)
        {
          double s = 0;
          for (int k = row_ptr[r]; k < row_ptr[r + 1]; ++k)
            s += values[k] * x[cols[k]];
          y[r] = s;
        }
    }
  };
} // namespace pfem_cut
