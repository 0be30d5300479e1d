#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <utility>

namespace pfem_cut
{
  namespace transfer
  {
    /// Solves A y = e_0 for a small SPD-ish matrix by Gaussian elimination
    /// with partial pivoting; false if (numerically) singular.
    /// Hand-written rather than Eigen's fixed-size PartialPivLU or LDLT:
    /// those give solutions that differ in the last bits for 24 % (LU) and
    /// 84 % (LDLT) of random 3x3 patch matrices, 62 % and 97 % of 4x4 ones
    /// (contrib/bench/transfer_fit.cc, which also times the three), and
    /// the stored histories (cut2d_short, cut2d_rake6_short, cut3d_short)
    /// and the cut2d forces depend on these bits. Eigen's LU also has no
    /// singularity test: here a pivot ≤ 1e-12 × the largest diagonal entry
    /// makes the caller fall back to the patch average.
    template <int n>
    bool
    solve_e0(std::array<std::array<double, n>, n> A, std::array<double, n> &y)
    {
      std::array<double, n> b{};
      b[0]             = 1.0;
      double max_diag = 0;
      for (int i = 0; i < n; ++i)
        max_diag = std::max(max_diag, std::abs(A[i][i]));
      for (int k = 0; k < n; ++k)
        {
          int p = k;
          for (int i = k + 1; i < n; ++i)
            if (std::abs(A[i][k]) > std::abs(A[p][k]))
              p = i;
          if (std::abs(A[p][k]) <= 1e-12 * max_diag)
            return false;
          std::swap(A[p], A[k]);
          std::swap(b[p], b[k]);
          for (int i = k + 1; i < n; ++i)
            {
              const double m = A[i][k] / A[k][k];
              for (int j = k; j < n; ++j)
                A[i][j] -= m * A[k][j];
              b[i] -= m * b[k];
            }
        }
      for (int i = n - 1; i >= 0; --i)
        {
          double s = b[i];
          for (int j = i + 1; j < n; ++j)
            s -= A[i][j] * y[j];
          y[i] = s / A[i][i];
        }
      return true;
    }
  } // namespace transfer
} // namespace pfem_cut
