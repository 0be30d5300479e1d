#pragma once

#include <Epetra_CrsMatrix.h>
#include <Epetra_Vector.h>

#include <cmath>

namespace pfem_cut
{
  /**
   * Scales A in place to D^{-1/2} A D^{-1/2}, D = |diag A| (a zero diagonal
   * entry is left unscaled), and returns D^{-1/2}. The u–p rows scale like
   * μ h^{dim-2} and h^dim/κ, some 25 orders of magnitude apart, which costs a
   * direct solver digits and Newton its quadratic rate; the caller scales
   * the right-hand side and the solution by the returned vector.
   */
  inline Epetra_Vector
  scale_symmetrically(Epetra_CrsMatrix &A)
  {
    Epetra_Vector scaling(A.RowMap());
    A.ExtractDiagonalCopy(scaling);
    for (int i = 0; i < scaling.MyLength(); ++i)
      scaling[i] = scaling[i] != 0.0 ? 1.0 / std::sqrt(std::abs(scaling[i])) : 1.0;
    A.LeftScale(scaling);
    A.RightScale(scaling);
    return scaling;
  }
} // namespace pfem_cut
