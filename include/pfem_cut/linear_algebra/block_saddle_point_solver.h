#pragma once

#include <deal.II/base/index_set.h>
#include <deal.II/base/point.h>
#include <deal.II/lac/trilinos_precondition.h>
#include <deal.II/lac/trilinos_vector.h>
#include <deal.II/lac/vector.h>

#include <pfem_cut/linear_algebra/owned_rows_matrix.h>

#include <Epetra_CrsMatrix.h>
#include <Epetra_Vector.h>

#include <array>
#include <memory>
#include <vector>

namespace pfem_cut
{
  /**
   * Newton's linear solve of the u–p tangent by GMRES with a block
   * preconditioner, for the sizes where a direct factorization costs too
   * much (3D; doc/linear_solvers.md has the measured crossover).
   *
   * The scaled tangent (D^{-1/2} K D^{-1/2}, newton_solver.cc) is split into
   *     [ A   Bᵀ ]   A: displacement block (material, geometric, contact),
   *     [ B   C  ]   C: −∫NN/κ − PPP (Eq. 4), negative definite,
   * and GMRES, right-preconditioned so that it stops on the true residual
   * |K x − b| ≤ η|b|, uses the block lower-triangular
   *     P = [ Â  0 ; B  Ŝ ],
   * with Â one smoothed-aggregation AMG V-cycle (Trilinos ML, Chebyshev
   * smoother, near-null space the rigid-body modes of the scaled A) and Ŝ
   * one AMG V-cycle of −(C − B diag(A)⁻¹ Bᵀ), the diagonal ("SIMPLE")
   * Schur complement. C carries the PPP term and the bulk modulus, and the
   * diagonal of A the plastic and contact stiffness of each node, so the
   * approximation follows both (cf. the pressure mass matrix of
   * step-56/ASPECT, which is the same for a constant viscosity).
   *
   * The two AMG hierarchies cost as much as the GMRES iterations of a
   * solve or more (38–64% of the linear-solve time, doc/linear_solvers.md),
   * so, as the LU factors of
   * LuReuseSolver, they are kept for the next Newton iterates of the same
   * sparsity pattern: between iterates the tangent changes by the plastic
   * state and the contact set only. A solve on kept hierarchies may take
   * at most twice the iterations of the last solve on fresh ones, plus 10;
   * beyond that they are rebuilt for the current tangent and the solve
   * starts again. A solve that does not reach η on fresh hierarchies
   * reports false and leaves x undefined; the caller then factorizes.
   */
  class BlockSaddlePointSolver
  {
  public:
    struct Statistics
    {
      unsigned int solves = 0, iterations = 0, failures = 0;
      /// Hierarchies built, solves on kept ones, kept ones given up.
      unsigned int setups = 0, reused_solves = 0, rejected_reuses = 0;
      /// Setup (the block split of every solve, the Schur product and both
      /// AMG hierarchies) and GMRES (rejected reuses included) [s].
      double setup_seconds = 0, iteration_seconds = 0;
    };

    /**
     * The DoF split of the matrices to come: `is_pressure[i]` for every
     * row, and the position of the vertex of every displacement row
     * (`dim` coordinates per row, all rows in order), for the rotations of
     * the near-null space. Rows of one vertex must be consecutive
     * (displacement components first), as deal.II numbers a P1 system.
     */
    void set_dof_layout(unsigned int dim, const std::vector<char> &is_pressure,
                        const std::vector<double> &coordinates);

    /// set_dof_layout() for a P1 u–p system from its vertex → DoF table
    /// (dim displacement DoFs, then the pressure) and the vertex positions;
    /// vertices with `used[v]` false carry no DoFs.
    template <int dim, typename DofIndex>
    void
    set_vertex_layout(const std::vector<std::array<DofIndex, dim + 1>> &vertex_dofs,
                      const std::vector<dealii::Point<dim>> &vertices, const std::vector<bool> &used,
                      std::size_t n_dofs)
    {
      std::vector<char>   is_pressure(n_dofs, 0);
      std::vector<double> x(n_dofs * dim, 0.0);
      for (std::size_t v = 0; v < vertex_dofs.size(); ++v)
        if (used[v])
          {
            is_pressure[vertex_dofs[v][dim]] = 1;
            for (unsigned int c = 0; c <= dim; ++c)
              for (unsigned int d = 0; d < dim; ++d)
                x[std::size_t(vertex_dofs[v][c]) * dim + d] = vertices[v][d];
          }
      set_dof_layout(dim, is_pressure, x);
    }

    /**
     * For a run on several ranks (after set_dof_layout()): the rows this
     * rank owns (`owned[i]`, every row of a vertex with its vertex). With
     * more than one rank in `comm`, solve() is distributed: A, its blocks and
     * the Schur approximation become Epetra matrices of the owned rows on
     * `comm`, the AMG hierarchies and GMRES work on them, and x is gathered
     * on every rank. The matrix passed to solve() is still the whole
     * (replicated) tangent.
     */
    void set_row_ownership(const std::vector<char> &owned, MPI_Comm comm);

    /// Forget the kept hierarchies (new sparsity pattern).
    void
    reset()
    {
      have_hierarchies        = false;
      distributed.pattern_set = false;
    }

    /**
     * Solves A x = b to |A x − b| ≤ tolerance |b| in at most
     * `max_iterations` GMRES iterations; `scaling` is D^{-1/2} of the
     * symmetric scaling that made A, which maps the rigid-body modes into
     * the scaled space. `reuse`: the kept hierarchies may serve (Newton
     * converges). Returns whether the tolerance was reached.
     */
    bool solve(Epetra_CrsMatrix &A, const Epetra_Vector &scaling, const double *b, double *x, double tolerance,
               unsigned int max_iterations, bool reuse);

    const Statistics &statistics() const { return counts; }

  private:
    /// The blocks of A in the split numbering: A (u×u), B (p×u), Bᵀ as it
    /// stands in A (u×p, rows of A), C (p×p).
    struct CsrBlock
    {
      std::vector<int>    row_ptr{0}, cols;
      std::vector<double> values;
      void clear();
      void end_row() { row_ptr.push_back(cols.size()); }
    };
    /// The rows of one rank, the maps and matrices of the distributed solve.
    struct DistributedRows
    {
      MPI_Comm                  comm   = MPI_COMM_SELF;
      bool                      active = false, pattern_set = false;
      std::vector<int>          owned;              ///< full rows owned, ascending
      std::vector<unsigned int> local_u, local_p;   ///< their local positions: u rows, p rows
      std::vector<unsigned int> block_u;            ///< u-block index of each local_u row
      std::vector<int>          counts, offsets, gathered; ///< every rank's owned rows, in rank order
      std::vector<int>          full_index, u_index, p_index; ///< row → index in A, in the u / p block (−1: none)
      dealii::IndexSet          full_set, u_set, p_set;
      OwnedRowsMatrix           A, A_uu, B, S;
    };
    bool solve_distributed(Epetra_CrsMatrix &A, const Epetra_Vector &scaling, const double *b, double *x,
                           double tolerance, unsigned int max_iterations, bool reuse);
    /// The patterns of the distributed matrices (once per sparsity pattern).
    void build_distributed_patterns(Epetra_CrsMatrix &A);
    bool gmres_distributed(const double *b, double *x, double tolerance, unsigned int max_iterations,
                           unsigned int &iterations);
    /// The AMG of the displacement block `matrix` (its local rows: the
    /// u-block rows `local_rows`), with the rigid-body modes.
    void setup_displacement_amg(const Epetra_CrsMatrix &matrix, const std::vector<unsigned int> &local_rows,
                                const Epetra_Vector &scaling);
    void split_blocks(Epetra_CrsMatrix &A);
    /// Rows `rows` (pressure-block indices) of −(C − B diag(A)⁻¹ Bᵀ), into
    /// `schur`, in that order.
    void form_schur_approximation(const std::vector<unsigned int> &rows);
    void setup_pressure_amg(const Epetra_CrsMatrix &S);
    /// Right-preconditioned GMRES; whether it reached the tolerance, with
    /// its iterations in `iterations`.
    bool gmres(Epetra_CrsMatrix &A, const double *b, double *x, double tolerance, unsigned int max_iterations,
               unsigned int &iterations);

    unsigned int              dim = 2;
    std::vector<char>         pressure_row;
    std::vector<double>       coordinates;
    std::vector<unsigned int> block_index; ///< row → its index in its block
    std::vector<unsigned int> u_rows, p_rows;

    /// Before the hierarchies, which refer to its matrices.
    DistributedRows           distributed;
    std::vector<unsigned int> all_u_rows; ///< 0 … n_u − 1: the local rows of the serial A_uu
    std::vector<unsigned int> all_p_rows; ///< 0 … n_p − 1

    CsrBlock                          uu, up, pu, pp, schur;
    std::unique_ptr<Epetra_CrsMatrix> A_uu, S_pp;
    std::vector<double>               null_space;
    dealii::TrilinosWrappers::PreconditionAMG amg_u, amg_p;

    bool         have_hierarchies = false;
    unsigned int fresh_iterations = 0; ///< of the last solve on fresh hierarchies
    Statistics   counts;

    friend struct BlockTriangularPreconditioner;
    friend struct DistributedBlockPreconditioner;
  };
} // namespace pfem_cut
