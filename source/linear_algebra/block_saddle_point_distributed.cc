// BlockSaddlePointSolver on several MPI ranks: the same method as the
// serial solve (block_saddle_point_solver.cc), with A, B, the displacement
// block and the Schur approximation as Epetra matrices of each rank's
// owned rows, so that the AMG hierarchies, their V-cycles and the GMRES
// products are divided among the ranks.
#include <pfem_cut/linear_algebra/block_saddle_point_solver.h>

#include <deal.II/base/timer.h>
#include <deal.II/lac/solver_control.h>
#include <deal.II/lac/solver_gmres.h>

#include <numeric>

namespace pfem_cut
{
  using namespace dealii;
  using DistributedVector = TrilinosWrappers::MPI::Vector;

  namespace
  {
    double *
    local_values(const DistributedVector &v)
    {
      return const_cast<DistributedVector &>(v).trilinos_vector()[0];
    }

    /// y = A x for the Krylov solver.
    struct DistributedOperator
    {
      const Epetra_CrsMatrix &A;
      void
      vmult(DistributedVector &y, const DistributedVector &x) const
      {
        A.Multiply(false, x.trilinos_vector(), y.trilinos_vector());
      }
    };
  } // namespace

  /// P⁻¹ of the block lower-triangular preconditioner, as in the serial
  /// BlockTriangularPreconditioner: z_u = Â⁻¹ r_u, z_p = Ŝ⁻¹ (r_p − B z_u).
  struct DistributedBlockPreconditioner
  {
    const BlockSaddlePointSolver &solver;
    mutable DistributedVector     r_u, r_p, z_u, z_p;

    explicit DistributedBlockPreconditioner(const BlockSaddlePointSolver &s)
      : solver(s)
      , r_u(s.distributed.u_set, s.distributed.comm)
      , r_p(s.distributed.p_set, s.distributed.comm)
      , z_u(r_u)
      , z_p(r_p)
    {}

    void
    vmult(DistributedVector &z, const DistributedVector &r) const
    {
      const auto   &d  = solver.distributed;
      const double *rv = local_values(r);
      double       *ru = local_values(r_u), *rp = local_values(r_p);
      for (unsigned int i = 0; i < d.local_u.size(); ++i)
        ru[i] = rv[d.local_u[i]];
      for (unsigned int i = 0; i < d.local_p.size(); ++i)
        rp[i] = rv[d.local_p[i]];
      solver.amg_u.vmult(z_u, r_u);
      d.B.matrix().Multiply(false, z_u.trilinos_vector(), z_p.trilinos_vector());
      const double *bz = local_values(z_p);
      for (unsigned int i = 0; i < d.local_p.size(); ++i)
        rp[i] = bz[i] - rp[i];
      solver.amg_p.vmult(z_p, r_p);
      double       *zv = local_values(z);
      const double *zu = local_values(z_u), *zp = local_values(z_p);
      for (unsigned int i = 0; i < d.local_u.size(); ++i)
        zv[d.local_u[i]] = zu[i];
      for (unsigned int i = 0; i < d.local_p.size(); ++i)
        zv[d.local_p[i]] = zp[i];
    }
  };

  void
  BlockSaddlePointSolver::build_distributed_patterns(Epetra_CrsMatrix &A)
  {
    DistributedRows &d = distributed;
    int    *row_ptr = nullptr, *cols = nullptr;
    double *values  = nullptr;
    A.ExtractCrsDataPointers(row_ptr, cols, values);
    std::vector<int> u_owned, p_owned;
    for (const int r : d.owned)
      (pressure_row[r] ? p_owned : u_owned).push_back(r);
    // The hierarchies refer to A_uu: released before it is replaced.
    amg_u.clear();
    amg_p.clear();
    have_hierarchies = false;
    const Epetra_Map full_map = d.full_set.make_trilinos_map(d.comm, false);
    const Epetra_Map u_map    = d.u_set.make_trilinos_map(d.comm, false);
    const Epetra_Map p_map    = d.p_set.make_trilinos_map(d.comm, false);
    d.A.build(row_ptr, cols, d.owned, d.full_index, d.full_index, full_map, full_map);
    d.A_uu.build(row_ptr, cols, u_owned, d.u_index, d.u_index, u_map, u_map);
    d.B.build(row_ptr, cols, p_owned, d.p_index, d.u_index, p_map, u_map);
    d.pattern_set = true;
  }

  bool
  BlockSaddlePointSolver::solve_distributed(Epetra_CrsMatrix &A, const Epetra_Vector &scaling, const double *b,
                                            double *x, double tolerance, unsigned int max_iterations, bool reuse)
  {
    DistributedRows &d = distributed;
    ++counts.solves;
    if (!A.StorageOptimized())
      A.OptimizeStorage();
    Timer setup_timer;
    if (!d.pattern_set)
      build_distributed_patterns(A);
    int    *row_ptr = nullptr, *cols = nullptr;
    double *values  = nullptr;
    A.ExtractCrsDataPointers(row_ptr, cols, values);
    d.A.update(values);
    d.B.update(values);
    counts.setup_seconds += setup_timer.wall_time();
    unsigned int iterations = 0;
    if (have_hierarchies && reuse)
      {
        if (gmres_distributed(b, x, tolerance, std::min(max_iterations, 2 * fresh_iterations + 10), iterations))
          {
            ++counts.reused_solves;
            return true;
          }
        ++counts.rejected_reuses;
      }
    setup_timer.restart();
    amg_u.clear();
    amg_p.clear();
    d.A_uu.update(values);
    // The Schur approximation of the owned pressure rows, from the
    // replicated blocks: row i of `schur` is owned pressure row i.
    split_blocks(A);
    std::vector<unsigned int> p_owned_block;
    for (const unsigned int i : d.local_p)
      p_owned_block.push_back(block_index[d.owned[i]]);
    form_schur_approximation(p_owned_block);
    std::vector<int> schur_rows(p_owned_block.size()), identity(p_rows.size());
    std::iota(schur_rows.begin(), schur_rows.end(), 0);
    std::iota(identity.begin(), identity.end(), 0);
    const Epetra_Map p_map = d.p_set.make_trilinos_map(d.comm, false);
    d.S.build(schur.row_ptr.data(), schur.cols.data(), schur_rows,
              std::vector<int>(p_owned_block.begin(), p_owned_block.end()), identity, p_map, p_map);
    d.S.update(schur.values.data());
    setup_displacement_amg(d.A_uu.matrix(), d.block_u, scaling);
    setup_pressure_amg(d.S.matrix());
    have_hierarchies = true;
    ++counts.setups;
    counts.setup_seconds += setup_timer.wall_time();
    const bool converged = gmres_distributed(b, x, tolerance, max_iterations, fresh_iterations);
    if (!converged)
      {
        ++counts.failures;
        have_hierarchies = false;
      }
    return converged;
  }

  bool
  BlockSaddlePointSolver::gmres_distributed(const double *b, double *x, double tolerance,
                                            unsigned int max_iterations, unsigned int &iterations)
  {
    const DistributedRows &d = distributed;
    Timer                  timer;
    DistributedVector      rhs(d.full_set, d.comm), solution(d.full_set, d.comm);
    double                *rv = local_values(rhs);
    for (unsigned int i = 0; i < d.owned.size(); ++i)
      rv[i] = b[d.owned[i]];
    SolverControl control(max_iterations, tolerance * rhs.l2_norm(), false, false);
    SolverGMRES<DistributedVector> solver(
      control, SolverGMRES<DistributedVector>::AdditionalData(std::min(max_iterations + 2, 202u), true));
    bool converged = true;
    try
      {
        solver.solve(DistributedOperator{d.A.matrix()}, solution, rhs, DistributedBlockPreconditioner(*this));
      }
    catch (const SolverControl::NoConvergence &)
      {
        converged = false;
      }
    iterations = control.last_step();
    counts.iterations += iterations;
    // x on every rank.
    std::vector<double> gathered(d.gathered.size());
    MPI_Allgatherv(local_values(solution), d.owned.size(), MPI_DOUBLE, gathered.data(), d.counts.data(),
                   d.offsets.data(), MPI_DOUBLE, d.comm);
    for (std::size_t j = 0; j < gathered.size(); ++j)
      x[d.gathered[j]] = gathered[j];
    counts.iteration_seconds += timer.wall_time();
    return converged;
  }
} // namespace pfem_cut
