#include <pfem_cut/linear_algebra/block_saddle_point_solver.h>
#include <pfem_cut/linear_algebra/csr_operator.h>

#include <deal.II/base/timer.h>
#include <deal.II/lac/solver_control.h>
#include <deal.II/lac/solver_gmres.h>

#include <Epetra_MpiComm.h>
#include <Epetra_Map.h>
#include <Teuchos_ParameterList.hpp>

#include <algorithm>
#include <cmath>
#include <numeric>

namespace pfem_cut
{
  using namespace dealii;

  void
  BlockSaddlePointSolver::CsrBlock::clear()
  {
    row_ptr.assign(1, 0);
    cols.clear();
    values.clear();
  }

  namespace
  {
    /// A serial Epetra matrix of the given CSR arrays (columns sorted).
    std::unique_ptr<Epetra_CrsMatrix>
    make_epetra_matrix(const std::vector<int> &row_ptr, const std::vector<int> &cols,
                       const std::vector<double> &values)
    {
      static const Epetra_MpiComm comm(MPI_COMM_SELF);
      const int                   n = row_ptr.size() - 1;
      Epetra_Map                  map(n, 0, comm);
      std::vector<int>            entries(n);
      for (int r = 0; r < n; ++r)
        entries[r] = row_ptr[r + 1] - row_ptr[r];
      auto matrix = std::make_unique<Epetra_CrsMatrix>(Copy, map, entries.data(), true);
      for (int r = 0; r < n; ++r)
        matrix->InsertGlobalValues(r, entries[r], values.data() + row_ptr[r], cols.data() + row_ptr[r]);
      matrix->FillComplete();
      matrix->OptimizeStorage();
      return matrix;
    }
  } // namespace

  /**
   * P⁻¹ of the lower block-triangular preconditioner:
   * z_u = Â⁻¹ r_u, z_p = Ŝ⁻¹ (r_p − B z_u), with Ŝ⁻¹ = −(AMG of −S).
   */
  struct BlockTriangularPreconditioner
  {
    const BlockSaddlePointSolver  &solver;
    mutable dealii::Vector<double> r_u, r_p, z_u, z_p;

    explicit BlockTriangularPreconditioner(const BlockSaddlePointSolver &s)
      : solver(s)
      , r_u(s.u_rows.size())
      , r_p(s.p_rows.size())
      , z_u(s.u_rows.size())
      , z_p(s.p_rows.size())
    {}

    void
    vmult(dealii::Vector<double> &z, const dealii::Vector<double> &r) const
    {
      for (unsigned int i = 0; i < solver.u_rows.size(); ++i)
        r_u[i] = r[solver.u_rows[i]];
      for (unsigned int i = 0; i < solver.p_rows.size(); ++i)
        r_p[i] = r[solver.p_rows[i]];
      solver.amg_u.vmult(z_u, r_u);
      // r_p − B z_u into z_p, then −(−S)⁻¹ of it.
      const auto &B = solver.pu;
      csr_vmult(B.row_ptr.data(), B.cols.data(), B.values.data(), solver.p_rows.size(), z_u.begin(), z_p.begin());
      for (unsigned int i = 0; i < r_p.size(); ++i)
        r_p[i] = z_p[i] - r_p[i];
      solver.amg_p.vmult(z_p, r_p);
      for (unsigned int i = 0; i < solver.u_rows.size(); ++i)
        z[solver.u_rows[i]] = z_u[i];
      for (unsigned int i = 0; i < solver.p_rows.size(); ++i)
        z[solver.p_rows[i]] = z_p[i];
    }
  };

  void
  BlockSaddlePointSolver::set_dof_layout(unsigned int d, const std::vector<char> &is_pressure,
                                         const std::vector<double> &x)
  {
    dim          = d;
    pressure_row = is_pressure;
    coordinates  = x;
    block_index.resize(is_pressure.size());
    u_rows.clear();
    p_rows.clear();
    for (unsigned int r = 0; r < is_pressure.size(); ++r)
      {
        auto &rows     = is_pressure[r] ? p_rows : u_rows;
        block_index[r] = rows.size();
        rows.push_back(r);
      }
    all_u_rows.resize(u_rows.size());
    std::iota(all_u_rows.begin(), all_u_rows.end(), 0u);
    all_p_rows.resize(p_rows.size());
    std::iota(all_p_rows.begin(), all_p_rows.end(), 0u);
    distributed.active = false;
  }

  void
  BlockSaddlePointSolver::set_row_ownership(const std::vector<char> &owned, MPI_Comm comm)
  {
    DistributedRows &d = distributed;
    const unsigned int n_ranks = Utilities::MPI::n_mpi_processes(comm);
    d.active               = n_ranks > 1;
    if (!d.active)
      return;
    std::vector<int> mine;
    for (unsigned int r = 0; r < owned.size(); ++r)
      if (owned[r])
        mine.push_back(r);
    if (mine != d.owned || d.comm != comm)
      d.pattern_set = false;
    d.comm  = comm;
    d.owned = std::move(mine);
    const unsigned int n = pressure_row.size();
    d.full_set = IndexSet(n);
    d.u_set    = IndexSet(u_rows.size());
    d.p_set    = IndexSet(p_rows.size());
    d.local_u.clear();
    d.local_p.clear();
    d.block_u.clear();
    std::vector<types::global_dof_index> full, u, p;
    for (unsigned int i = 0; i < d.owned.size(); ++i)
      {
        const int r = d.owned[i];
        full.push_back(r);
        if (pressure_row[r])
          {
            d.local_p.push_back(i);
            p.push_back(block_index[r]);
          }
        else
          {
            d.local_u.push_back(i);
            d.block_u.push_back(block_index[r]);
            u.push_back(block_index[r]);
          }
      }
    d.full_set.add_indices(full.begin(), full.end());
    d.u_set.add_indices(u.begin(), u.end());
    d.p_set.add_indices(p.begin(), p.end());
    d.full_set.compress();
    d.u_set.compress();
    d.p_set.compress();

    // Every rank's rows, to gather x.
    const int my_count = d.owned.size();
    d.counts.assign(n_ranks, 0);
    MPI_Allgather(&my_count, 1, MPI_INT, d.counts.data(), 1, MPI_INT, comm);
    d.offsets.assign(n_ranks + 1, 0);
    for (unsigned int r = 0; r < n_ranks; ++r)
      d.offsets[r + 1] = d.offsets[r] + d.counts[r];
    d.gathered.resize(d.offsets[n_ranks]);
    MPI_Allgatherv(d.owned.data(), my_count, MPI_INT, d.gathered.data(), d.counts.data(), d.offsets.data(), MPI_INT,
                   comm);

    d.full_index.resize(n);
    d.u_index.resize(n);
    d.p_index.resize(n);
    for (unsigned int r = 0; r < n; ++r)
      {
        d.full_index[r] = r;
        d.u_index[r]    = pressure_row[r] ? -1 : int(block_index[r]);
        d.p_index[r]    = pressure_row[r] ? int(block_index[r]) : -1;
      }
  }

  void
  BlockSaddlePointSolver::split_blocks(Epetra_CrsMatrix &A)
  {
    int    *row_ptr = nullptr, *cols = nullptr;
    double *values  = nullptr;
    A.ExtractCrsDataPointers(row_ptr, cols, values);
    for (CsrBlock *block : {&uu, &up, &pu, &pp})
      block->clear();
    for (const bool pressure : {false, true})
      for (const unsigned int r : pressure ? p_rows : u_rows)
        {
          for (int k = row_ptr[r]; k < row_ptr[r + 1]; ++k)
            {
              const int c        = cols[k];
              CsrBlock &block    = pressure ? (pressure_row[c] ? pp : pu) : (pressure_row[c] ? up : uu);
              block.cols.push_back(block_index[c]);
              block.values.push_back(values[k]);
            }
          (pressure ? pu : uu).end_row();
          (pressure ? pp : up).end_row();
        }
  }

  void
  BlockSaddlePointSolver::form_schur_approximation(const std::vector<unsigned int> &rows)
  {
    const unsigned int  n_u = u_rows.size(), n_p = p_rows.size();
    std::vector<double> inverse_diagonal(n_u, 0.0);
    for (unsigned int r = 0; r < n_u; ++r)
      for (int k = uu.row_ptr[r]; k < uu.row_ptr[r + 1]; ++k)
        if (uu.cols[k] == int(r) && std::abs(uu.values[k]) > 1e-300)
          inverse_diagonal[r] = 1.0 / uu.values[k];

    // Row by row with a dense accumulator and the list of its nonzeros.
    schur.clear();
    std::vector<double> row(n_p, 0.0);
    std::vector<char>   used(n_p, 0);
    std::vector<int>    touched;
    for (const unsigned int i : rows)
      {
        touched.clear();
        auto add = [&](int j, double v) {
          if (!used[j])
            {
              used[j] = 1;
              touched.push_back(j);
            }
          row[j] += v;
        };
        for (int k = pp.row_ptr[i]; k < pp.row_ptr[i + 1]; ++k)
          add(pp.cols[k], -pp.values[k]);
        for (int k = pu.row_ptr[i]; k < pu.row_ptr[i + 1]; ++k)
          {
            const int    m = pu.cols[k];
            const double w = pu.values[k] * inverse_diagonal[m];
            for (int l = up.row_ptr[m]; l < up.row_ptr[m + 1]; ++l)
              add(up.cols[l], w * up.values[l]);
          }
        std::sort(touched.begin(), touched.end());
        for (const int j : touched)
          {
            schur.cols.push_back(j);
            schur.values.push_back(row[j]);
            row[j]  = 0;
            used[j] = 0;
          }
        schur.end_row();
      }
  }

  void
  BlockSaddlePointSolver::setup_displacement_amg(const Epetra_CrsMatrix &matrix,
                                                 const std::vector<unsigned int> &local_rows,
                                                 const Epetra_Vector &scaling)
  {
    // Rigid-body modes of the unscaled operator, r, are D^{1/2} r = r / s
    // for the scaled one: translations and the rotations about the origin
    // (one in 2D, three in 3D), by the vertex positions.
    const unsigned int n_u = local_rows.size(), n_rotations = dim == 2 ? 1 : 3, n_modes = dim + n_rotations;
    null_space.assign(std::size_t(n_modes) * n_u, 0.0);
    for (unsigned int i = 0; i < n_u; ++i)
      {
        const unsigned int row = u_rows[local_rows[i]], component = local_rows[i] % dim;
        const double       w   = 1.0 / scaling[row];
        const double      *x   = &coordinates[std::size_t(row) * dim];
        null_space[std::size_t(component) * n_u + i] = w;
        // Rotation about axis a: e_a × x, component c of it.
        auto rotation = [&](unsigned int a) {
          const unsigned int b = (a + 1) % 3, c = (a + 2) % 3; // e_a × x = (x_b e_c − x_c e_b)
          const double       xb = b < dim ? x[b] : 0, xc = c < dim ? x[c] : 0;
          return component == c ? xb : component == b ? -xc : 0.0;
        };
        if (dim == 2)
          null_space[std::size_t(dim) * n_u + i] = w * rotation(2);
        else
          for (unsigned int a = 0; a < 3; ++a)
            null_space[std::size_t(dim + a) * n_u + i] = w * rotation(a);
      }

    Teuchos::ParameterList                       list;
    std::unique_ptr<Epetra_MultiVector>          unused_modes;
    TrilinosWrappers::PreconditionAMG::AdditionalData data;
    data.elliptic              = true;
    data.smoother_sweeps       = 2;
    data.aggregation_threshold = 0.02;
    data.set_parameters(list, unused_modes, matrix);
    list.set("PDE equations", int(dim));
    list.set("null space: type", "pre-computed");
    list.set("null space: dimension", int(n_modes));
    list.set("null space: vectors", null_space.data());
    list.set("ML output", 0);
    amg_u.initialize(matrix, list);
  }

  void
  BlockSaddlePointSolver::setup_pressure_amg(const Epetra_CrsMatrix &S)
  {
    TrilinosWrappers::PreconditionAMG::AdditionalData data;
    data.elliptic        = true;
    data.smoother_sweeps = 2;
    amg_p.initialize(S, data);
  }

  bool
  BlockSaddlePointSolver::gmres(Epetra_CrsMatrix &A, const double *b, double *x, double tolerance,
                                unsigned int max_iterations, unsigned int &iterations)
  {
    Timer                  timer;
    const unsigned int     n = A.NumMyRows();
    dealii::Vector<double> rhs(b, b + n), solution(n);
    SolverControl          control(max_iterations, tolerance * rhs.l2_norm(), false, false);
    // Right preconditioning: GMRES measures the true residual |A x − b|.
    SolverGMRES<dealii::Vector<double>> solver(
      control, SolverGMRES<dealii::Vector<double>>::AdditionalData(std::min(max_iterations + 2, 202u), true));
    bool converged = true;
    try
      {
        solver.solve(CsrOperator(A), solution, rhs, BlockTriangularPreconditioner(*this));
      }
    catch (const SolverControl::NoConvergence &)
      {
        converged = false;
      }
    iterations = control.last_step();
    counts.iterations += iterations;
    counts.iteration_seconds += timer.wall_time();
    std::copy(solution.begin(), solution.end(), x);
    return converged;
  }

  bool
  BlockSaddlePointSolver::solve(Epetra_CrsMatrix &A, const Epetra_Vector &scaling, const double *b, double *x,
                                double tolerance, unsigned int max_iterations, bool reuse)
  {
    if (distributed.active)
      return solve_distributed(A, scaling, b, x, tolerance, max_iterations, reuse);
    ++counts.solves;
    if (!A.StorageOptimized())
      A.OptimizeStorage();
    Timer setup_timer;
    split_blocks(A); // B of this tangent, also under kept hierarchies
    counts.setup_seconds += setup_timer.wall_time();
    unsigned int iterations = 0;
    if (have_hierarchies && reuse)
      {
        if (gmres(A, b, x, tolerance, std::min(max_iterations, 2 * fresh_iterations + 10), iterations))
          {
            ++counts.reused_solves;
            return true;
          }
        ++counts.rejected_reuses;
      }
    setup_timer.restart();
    form_schur_approximation(all_p_rows);
    // Each AMG refers to its matrix: released before the matrix is replaced.
    amg_u.clear();
    amg_p.clear();
    A_uu = make_epetra_matrix(uu.row_ptr, uu.cols, uu.values);
    S_pp = make_epetra_matrix(schur.row_ptr, schur.cols, schur.values);
    setup_displacement_amg(*A_uu, all_u_rows, scaling);
    setup_pressure_amg(*S_pp);
    have_hierarchies = true;
    ++counts.setups;
    counts.setup_seconds += setup_timer.wall_time();
    const bool converged = gmres(A, b, x, tolerance, max_iterations, fresh_iterations);
    if (!converged)
      {
        ++counts.failures;
        have_hierarchies = false; // they did not serve this tangent: no reuse
      }
    return converged;
  }
} // namespace pfem_cut
