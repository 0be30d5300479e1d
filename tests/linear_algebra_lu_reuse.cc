// LuReuseSolver (linear_algebra/lu_reuse_solver.h): GMRES preconditioned by
// the LU factors of an earlier matrix of the same pattern, refactorizing
// where that does not reach the tolerance. On a 2D five-point operator with
// an unsymmetric convection part (n = 900), checks:
//  * the first solve factorizes and is exact to round-off;
//  * a 1% change of every diagonal entry is solved on the kept factors in
//    a few GMRES iterations (6: the operator is ill-conditioned, so 1% of A
//    is far more of its smallest eigenvalues), to the requested residual;
//  * a penalty-like change of a few rows on top (a node entering contact:
//    ×1e6 on its diagonal), a low-rank change, is solved on the kept
//    factors too, in under the 10 iterations allowed;
//  * a matrix far from the factorized one is not: GMRES stops at the
//    iteration limit, the matrix is factorized and solved to round-off;
//  * reset() (a new pattern) and max_iterations = 0 always factorize.
#include <pfem_cut/linear_algebra/lu_reuse_solver.h>

#include <Epetra_CrsMatrix.h>
#include <Epetra_Map.h>
#include <Epetra_SerialComm.h>

#include "test_checks.h"

#include <cmath>
#include <vector>

using namespace pfem_cut;
using test_checks::check;

namespace
{
  constexpr int m = 30, n = m * m;

  /// −Δ + c·∂x on an m×m grid (sorted columns), diagonal shifted by `shift`.
  Epetra_CrsMatrix
  make_matrix(const Epetra_Map &map, double c)
  {
    Epetra_CrsMatrix A(Copy, map, 5);
    for (int i = 0; i < m; ++i)
      for (int j = 0; j < m; ++j)
        {
          const int           r = i * m + j;
          std::vector<int>    cols;
          std::vector<double> vals;
          auto add = [&](int col, double v) { cols.push_back(col), vals.push_back(v); };
          if (i > 0)
            add(r - m, -1.0);
          if (j > 0)
            add(r - 1, -1.0 - c);
          add(r, 4.0);
          if (j < m - 1)
            add(r + 1, -1.0 + c);
          if (i < m - 1)
            add(r + m, -1.0);
          A.InsertGlobalValues(r, cols.size(), vals.data(), cols.data());
        }
    A.FillComplete();
    A.OptimizeStorage();
    return A;
  }

  double
  relative_residual(Epetra_CrsMatrix &A, const std::vector<double> &x, const std::vector<double> &b)
  {
    return csr_relative_residual(A, x.data(), b.data());
  }

  /// Multiplies the diagonal entry of row r by f.
  void
  scale_diagonal(Epetra_CrsMatrix &A, int r, double f)
  {
    int    *row_ptr, *cols;
    double *values;
    A.ExtractCrsDataPointers(row_ptr, cols, values);
    for (int k = row_ptr[r]; k < row_ptr[r + 1]; ++k)
      if (cols[k] == r)
        values[k] *= f;
  }
} // namespace

int
main()
{
  Epetra_SerialComm comm;
  Epetra_Map        map(n, 0, comm);
  Epetra_CrsMatrix  A = make_matrix(map, 0.3);
  std::vector<double> b(n), x(n);
  test_checks::PseudoRandom rnd(3);
  for (double &v : b)
    v = rnd();

  LuReuseSolver solver;
  const auto   &s = solver.statistics();
  solver.solve(A, b.data(), x.data(), 1e-8, 10, "test");
  check(s.factorizations == 1 && s.reused_solves == 0, "first solve: one factorization, no reuse",
        s.factorizations, 1, 0);
  check(relative_residual(A, x, b) < 1e-12, "first solve: |Ax-b|/|b|", relative_residual(A, x, b), 0, 1e-12);

  for (int r = 0; r < n; ++r)
    scale_diagonal(A, r, 1.0 + 0.02 * rnd());
  solver.solve(A, b.data(), x.data(), 1e-8, 10, "test");
  const unsigned int its_diagonal = s.gmres_iterations;
  check(s.factorizations == 1 && s.reused_solves == 1, "1% diagonal change: solved on the kept factors",
        s.reused_solves, 1, 0);
  check(its_diagonal >= 1 && its_diagonal <= 8, "1% diagonal change: GMRES iterations in [1, 8]", its_diagonal, 4.5, 3.5);
  check(relative_residual(A, x, b) <= 1e-8, "1% diagonal change: |Ax-b|/|b| <= 1e-8", relative_residual(A, x, b),
        0, 1e-8);

  for (const int r : {17, 418, 419})
    scale_diagonal(A, r, 1e6);
  solver.solve(A, b.data(), x.data(), 1e-8, 10, "test");
  const unsigned int its_penalty = s.gmres_iterations - its_diagonal;
  check(s.factorizations == 1 && s.reused_solves == 2, "penalty on 3 rows: solved on the kept factors",
        s.reused_solves, 2, 0);
  check(its_penalty >= 1 && its_penalty < 10, "penalty on 3 rows: GMRES iterations in [1, 10)", its_penalty, 5, 4);
  check(relative_residual(A, x, b) <= 1e-8, "penalty on 3 rows: |Ax-b|/|b| <= 1e-8", relative_residual(A, x, b),
        0, 1e-8);

  Epetra_CrsMatrix B = make_matrix(map, 0.9);
  for (int r = 0; r < n; ++r)
    scale_diagonal(B, r, 0.3 + 2.0 * (rnd() + 0.5));
  solver.solve(B, b.data(), x.data(), 1e-8, 3, "test");
  check(s.rejected_reuses == 1 && s.factorizations == 2, "far matrix: reuse rejected, factorized",
        s.rejected_reuses, 1, 0);
  check(relative_residual(B, x, b) < 1e-12, "far matrix: |Bx-b|/|b|", relative_residual(B, x, b), 0, 1e-12);

  solver.reset();
  solver.solve(B, b.data(), x.data(), 1e-8, 10, "test");
  check(s.factorizations == 3, "after reset(): factorized", s.factorizations, 3, 0);
  solver.solve(B, b.data(), x.data(), 1e-8, 0, "test");
  check(s.factorizations == 4 && s.reused_solves == 2, "max_iterations 0: factorized", s.factorizations, 4, 0);
  check(relative_residual(B, x, b) < 1e-12, "max_iterations 0: |Bx-b|/|b|", relative_residual(B, x, b), 0, 1e-12);
  return test_checks::failures == 0 ? 0 : 1;
}
