// Newton–Raphson with a backtracking line search for the mixed u–p problem
// (doc/theory.md, "Newton"), the scaled linear solve, and the check of the
// assembled tangent against finite differences of the residual.
#include <pfem_cut/base/mpi_ranks.h>
#include <pfem_cut/base/string_lists.h>
#include <pfem_cut/linear_algebra/diagonal_scaling.h>
#include <pfem_cut/mechanics/mixed_mechanics.h>

#include <deal.II/base/timer.h>
#include <deal.II/lac/solver_control.h>
#include <deal.II/lac/solver_gmres.h>
#include <deal.II/lac/trilinos_precondition.h>
#include <deal.II/lac/trilinos_solver.h>
#include <deal.II/lac/trilinos_vector.h>

#include <Epetra_CrsMatrix.h>
#include <Epetra_Vector.h>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace pfem_cut
{
  namespace
  {
    /**
     * Backtracking: a step that raises the residual, or inverts an element,
     * is halved (up to max_backtracks times) before the next Newton
     * iteration; the assembly at the trial point serves both. The merit
     * function uses the scales of the step's first iterate, frozen: the
     * relative residual's own scale contains the contact forces of the
     * iterate, which change by orders of magnitude when nodes enter or
     * leave contact.
     */
    struct Backtracking
    {
      static constexpr unsigned int max_backtracks = 8;
      double                        step_length = 1, merit_base = 0, r_base = 0;
      std::array<double, 2>         frozen_scale{};
      unsigned int                  backtracks = 0;

      /// |R_u|, |R_p| of `norms` (MixedMechanics::last_residual_norms) over
      /// the frozen scales.
      double
      merit(const std::array<double, 4> &norms) const
      {
        return std::hypot(norms[0] / frozen_scale[0], norms[1] / frozen_scale[1]);
      }

      /// Whether the iterate `it` with relative residual r (and `failure`)
      /// is to be halved. Near the tolerance the residual is at round-off
      /// level and may rise a little: that is no reason to backtrack. A step
      /// is rejected only if both measures got worse: the frozen merit
      /// (robust when contact forces jump) and the relative residual.
      bool
      rejects(unsigned int it, double r, const std::string &failure, const std::array<double, 4> &norms,
              double tolerance) const
      {
        const bool worse =
          it > 0 && (!failure.empty() || (merit(norms) > merit_base && r > r_base && r > 10 * tolerance));
        return worse && backtracks < max_backtracks;
      }

      /// After a full Newton correction at relative residual r.
      void
      start_from(double r, const std::array<double, 4> &norms)
      {
        step_length = 1;
        backtracks  = 0;
        merit_base  = merit(norms);
        r_base      = r;
      }
    };
  } // namespace

  template <int dim>
  std::string
  MixedMechanics<dim>::solve_linear(dealii::Vector<double> &du, double r, bool reuse_factors)
  {
    std::string                  failure;
    Timer                        timer;
    const IndexSet               all = complete_index_set(dof_handler.n_dofs());
    TrilinosWrappers::MPI::Vector x(all, MPI_COMM_SELF), b(all, MPI_COMM_SELF);
    b = residual;
    b *= -1.0;

    // Symmetric diagonal scaling D^{-1/2} K D^{-1/2} (scale_symmetrically).
    Epetra_CrsMatrix &A       = const_cast<Epetra_CrsMatrix &>(matrix.trilinos_matrix());
    Epetra_Vector     scaling = scale_symmetrically(A);
    Epetra_Vector &bv = *b.trilinos_vector()(0);
    bv.Multiply(1.0, scaling, bv, 0.0);

    // Inexact Newton ('umfpack' on kept factors, 'amg'): a linear residual
    // η|b| with η ∝ r leaves the quadratic rate, r_{k+1} ≈ (η/r_k + C) r_k²,
    // intact.
    const double   eta      = std::clamp(0.1 * r, 1e-12, 1e-2);
    Epetra_Vector &x_vector = *x.trilinos_vector()(0);
    if (linear_solver == "umfpack")
      umfpack.solve(A, &bv[0], &x_vector[0], eta, reuse_factors ? parameters.reuse_iterations : 0, "mechanics");
    else if (linear_solver == "amg")
      failure = solve_block_preconditioned(A, scaling, &bv[0], &x_vector[0], eta, reuse_factors);
    else if (linear_solver == "direct")
      {
        SolverControl                  control(1, 0);
        TrilinosWrappers::SolverDirect solver(control,
                                              TrilinosWrappers::SolverDirect::AdditionalData(false, "Amesos_Mumps"));
        solver.solve(matrix, x, b);
      }
    else
      {
        SolverControl control(5000, parameters.iterative_tolerance * b.l2_norm());
        TrilinosWrappers::PreconditionILU ilu;
        TrilinosWrappers::PreconditionILU::AdditionalData data(1);
        ilu.initialize(matrix, data);
        SolverGMRES<TrilinosWrappers::MPI::Vector> gmres(
          control, SolverGMRES<TrilinosWrappers::MPI::Vector>::AdditionalData(200));
        gmres.solve(matrix, x, b, ilu);
      }
    Epetra_Vector &xv = *x.trilinos_vector()(0);
    xv.Multiply(1.0, scaling, xv, 0.0);
    // Undo the scaling: the matrix is reassembled anyway, but keep it true.
    for (int i = 0; i < scaling.MyLength(); ++i)
      scaling[i] = 1.0 / scaling[i];
    A.LeftScale(scaling);
    A.RightScale(scaling);
    du = x;
    constraints.distribute(du);
    solve_seconds += timer.wall_time();
    return failure;
  }

  template <int dim>
  std::string
  MixedMechanics<dim>::solve_block_preconditioned(Epetra_CrsMatrix &A, const Epetra_Vector &scaling,
                                                  const double *b, double *x, double eta, bool reuse)
  {
    if (!block_layout_current)
      {
        // The split and the vertex positions x_n for the rigid-body modes.
        block_solver.set_vertex_layout<dim>(vertex_to_dof, tria->get_vertices(), tria->get_used_vertices(),
                                            dof_handler.n_dofs());
        if (partition.distributed())
          {
            std::vector<char> owned(dof_handler.n_dofs(), 0);
            for (unsigned int v = 0; v < vertex_to_dof.size(); ++v)
              if (tria->vertex_used(v) && partition.owns_vertex(v))
                for (const auto dof : vertex_to_dof[v])
                  owned[dof] = 1;
            block_solver.set_row_ownership(owned, partition.communicator());
          }
        block_layout_current = true;
      }
    if (block_solver.solve(A, scaling, b, x, eta, parameters.iterative_max_iterations, reuse))
      return "";
    // GMRES did not reach η: this one solve by factorization. In 3D at some
    // 1e5 DoFs the factors need more memory than there is (every rank
    // factorizes the whole tangent): then the Newton step fails and Δt is
    // cut, where GMRES has an easier system, instead of the run ending. Any
    // failure of the factorization is taken so; the ranks agree on it, as
    // on GMRES's (its norms are global).
    ++block_solver_fallbacks;
    std::string failure;
    try
      {
        umfpack.solve(A, b, x, eta, 0, "mechanics");
      }
    catch (const std::exception &e)
      {
        failure = "GMRES did not reach its tolerance in " + std::to_string(parameters.iterative_max_iterations) +
                  " iterations (Solver/Iterative max iterations), and the factorization in its place failed: " +
                  exception_essence(e.what());
      }
    return first_message_across_ranks(failure, run_communicator());
  }

  template <int dim>
  void
  MixedMechanics<dim>::set_initial_guess(double dt, bool extrapolate)
  {
    // The last increment scaled to this Δt (or none), pressure as is, then
    // the prescribed values.
    const double scale = (extrapolate && previous_dt > 0) ? dt / previous_dt : 0.0;
    for (unsigned int v = 0; v < vertex_to_dof.size(); ++v)
      {
        for (unsigned int d = 0; d < dim; ++d)
          solution(vertex_to_dof[v][d]) = scale * vertex_du[v][d];
        solution(vertex_to_dof[v][dim]) = vertex_p[v];
      }
    for (const auto &[dof, value] : prescribed)
      solution(dof) = value;
  }

  template <int dim>
  double
  MixedMechanics<dim>::relative_correction(const dealii::Vector<double> &du) const
  {
    double du2 = 0, u2 = 0;
    for (const auto &vd : vertex_to_dof)
      for (unsigned int d = 0; d < dim; ++d)
        {
          du2 += du(vd[d]) * du(vd[d]);
          u2 += solution(vd[d]) * solution(vd[d]);
        }
    // Floor: a displacement of 1e-6 of the mean cell size per vertex, so
    // that a body (nearly) at rest can converge.
    const double u_floor2 = std::pow(1e-6 * length_scale, 2) * vertex_to_dof.size();
    return std::sqrt(du2 / std::max(u2, u_floor2));
  }

  template <int dim>
  NewtonReport
  MixedMechanics<dim>::solve_step(double t_n, double dt, const MechanicalBoundaryConditions<dim> &bc,
                                  const NodalContribution<dim> *contact)
  {
    NewtonReport report;
    make_constraints(dt, bc);
    bool extrapolated = parameters.extrapolate_initial_guess && previous_dt > 0;
    set_initial_guess(dt, extrapolated);

    dealii::Vector<double> du(solution.size());
    double                 increment_ratio = 1;
    Backtracking           line_search;
    // The tangent is formed with the residual, except where the iterate is
    // expected to be the converged one: the last correction was below the
    // increment tolerance and the residual before it below √tol, so that
    // the quadratic rate puts the new residual at about tol. If the
    // prediction fails, the same iterate is assembled again with the
    // tangent. This saves the tangent of the last assembly of most steps.
    bool       with_matrix = true;
    const auto halve       = [&]() {
      line_search.step_length *= 0.5;
      solution.add(-line_search.step_length, du);
      ++line_search.backtracks;
      ++report.line_search_cuts;
      with_matrix = true;
    };
    // The last step's increment, carried by the particles through the
    // remesh, can invert a small new cell next to the tool: that is the
    // guess failing, not the step. Start from Δu = 0 instead of cutting Δt.
    const auto reset_guess = [&]() {
      extrapolated = false;
      set_initial_guess(dt, false);
      ++report.predictor_resets;
    };
    for (unsigned int it = 0; it <= parameters.max_iterations;)
      {
        // An iterate that inverts a cell is halved (the guess: reset)
        // before it is assembled: the assembly would fail at that cell, and
        // the test costs some tens of flops a cell. Near the tool one correction
        // can take several halvings to be admissible.
        if ((it == 0 && extrapolated) || (it > 0 && line_search.backtracks < Backtracking::max_backtracks))
          if (const int cell = first_inverted_cell(); cell >= 0)
            {
              // Recorded before halve() changes the iterate: the one tested.
              if (iteration_trace)
                report.trace.push_back(inverted_record(
                  it, it > 0 ? NewtonIterate::Outcome::inverted : NewtonIterate::Outcome::reset, cell,
                  line_search.step_length));
              if (it > 0)
                halve();
              else
                reset_guess();
              continue;
            }
        std::string  failure;
        const double r = assemble(bc, contact, t_n, dt, with_matrix, failure);
        const auto   note = [&](NewtonIterate::Outcome outcome) {
          if (iteration_trace)
            report.trace.push_back(
              iterate_record(it, outcome, failure.empty() ? r : std::nan(""), line_search.step_length));
        };
        if (it == 0 && failure.empty())
          line_search.frozen_scale = {{last_residual_norms[2], last_residual_norms[3]}};
        if (line_search.rejects(it, r, failure, last_residual_norms, parameters.residual_tolerance))
          {
            note(NewtonIterate::Outcome::halved);
            halve();
            continue;
          }
        if (!failure.empty() && it == 0 && extrapolated)
          {
            // A constitutive update or a non-finite residual at the guess.
            note(NewtonIterate::Outcome::reset);
            reset_guess();
            continue;
          }
        if (!failure.empty())
          {
            note(NewtonIterate::Outcome::failed);
            report.failure = "Newton iteration " + std::to_string(it) + ": " + failure;
            return report;
          }
        report.residuals.push_back(r);
        if (it > 0 && r < parameters.residual_tolerance &&
            increment_ratio * line_search.step_length < parameters.increment_tolerance)
          {
            note(NewtonIterate::Outcome::accepted);
            report.converged  = true;
            report.iterations = it;
            last_dt           = dt;
            return report;
          }
        if (!with_matrix)
          {
            // Not converged after all: this iterate again, with the tangent.
            note(NewtonIterate::Outcome::reassembled);
            report.residuals.pop_back();
            with_matrix = true;
            ++report.extra_assemblies;
            continue;
          }
        note(NewtonIterate::Outcome::accepted);
        if (it == parameters.max_iterations)
          break;
        if (it > 2 && r > 1e4 * report.residuals.front())
          {
            report.failure = "Newton diverged at iteration " + std::to_string(it) + " (relative residual " +
                             std::to_string(r) + ")";
            return report;
          }
        // The kept factors only while Newton converges: after a
        // backtracked step, or where the residual did not halve, the exact
        // tangent (a hard step near the tool must not also carry an
        // inexact direction).
        const std::size_t n_r = report.residuals.size();
        const bool        converging =
          line_search.backtracks == 0 && (n_r < 2 || r < 0.5 * report.residuals[n_r - 2]);
        if (const std::string solve_failure = solve_linear(du, r, converging); !solve_failure.empty())
          {
            if (iteration_trace)
              report.trace.push_back(iterate_record(it, NewtonIterate::Outcome::failed, std::nan(""), 1.0));
            report.failure = "Newton iteration " + std::to_string(it) + ": " + solve_failure;
            return report;
          }
        solution += du;
        line_search.start_from(r, last_residual_norms);
        increment_ratio   = relative_correction(du);
        with_matrix       = !(increment_ratio < parameters.increment_tolerance &&
                        r < std::sqrt(parameters.residual_tolerance));
        report.iterations = ++it;
      }
    describe_nonconvergence(report);
    return report;
  }

  template <int dim>
  Point<dim>
  MixedMechanics<dim>::trial_position(unsigned int v) const
  {
    Point<dim> x = tria->get_vertices()[v];
    for (unsigned int d = 0; d < dim; ++d)
      x[d] += solution(vertex_to_dof[v][d]);
    return x;
  }

  template <int dim>
  typename MixedMechanics<dim>::LargestResidual
  MixedMechanics<dim>::largest_nodal_residual() const
  {
    LargestResidual largest;
    double          largest2 = -1;
    for (unsigned int v = 0; v < vertex_to_dof.size(); ++v)
      {
        if (!tria->vertex_used(v))
          continue; // no DoFs: vertex_to_dof holds zeros there
        double r2 = 0;
        for (unsigned int d = 0; d < dim; ++d)
          r2 += residual(vertex_to_dof[v][d]) * residual(vertex_to_dof[v][d]);
        if (r2 > largest2)
          {
            largest2       = r2;
            largest.vertex = v;
          }
      }
    if (largest.vertex < 0)
      return largest;
    largest.norm     = std::sqrt(largest2);
    largest.position = trial_position(largest.vertex);
    return largest;
  }

  template <int dim>
  NewtonIterate
  MixedMechanics<dim>::iterate_record(unsigned int it, NewtonIterate::Outcome outcome, double r,
                                      double step_length) const
  {
    NewtonIterate record;
    record.iteration   = it;
    record.outcome     = outcome;
    record.residual    = r;
    // A failed assembly leaves the norms of the last one that succeeded.
    record.residual_u  = std::isnan(r) ? r : last_residual_norms[0] / std::max(last_residual_norms[2], 1e-300);
    record.residual_p  = std::isnan(r) ? r : last_residual_norms[1] / std::max(last_residual_norms[3], 1e-300);
    record.step_length = step_length;
    const LargestResidual largest = largest_nodal_residual();
    if (largest.vertex >= 0)
      {
        record.largest_node_residual    = largest.norm / std::max(last_residual_norms[2], 1e-300);
        record.largest_node_on_boundary = boundary_measure[largest.vertex] > 0;
        for (unsigned int d = 0; d < dim; ++d)
          record.largest_node_position[d] = largest.position[d];
      }
    return record;
  }

  template <int dim>
  NewtonIterate
  MixedMechanics<dim>::inverted_record(unsigned int it, NewtonIterate::Outcome outcome, unsigned int cell,
                                       double step_length) const
  {
    NewtonIterate record;
    record.iteration             = it;
    record.outcome               = outcome;
    record.residual              = std::nan("");
    record.residual_u            = std::nan("");
    record.residual_p            = std::nan("");
    record.step_length           = step_length;
    record.largest_node_residual = std::nan("");
    for (const unsigned int v : cell_geometry[cell].vertices)
      {
        record.largest_node_on_boundary |= boundary_measure[v] > 0;
        const Point<dim> x = trial_position(v);
        for (unsigned int d = 0; d < dim; ++d)
          record.largest_node_position[d] += x[d] / (dim + 1);
      }
    return record;
  }

  template <int dim>
  void
  MixedMechanics<dim>::describe_nonconvergence(NewtonReport &report) const
  {
    // Where: the vertex carrying the largest out-of-balance force.
    const LargestResidual largest = largest_nodal_residual();
    report.worst_vertex           = largest.vertex;
    std::ostringstream s;
    s << "Newton did not converge in " << parameters.max_iterations << " iterations (relative residual "
      << report.residuals.back() << ", tolerance " << parameters.residual_tolerance << ")";
    if (largest.vertex >= 0)
      {
        for (unsigned int d = 0; d < dim; ++d)
          report.worst_position[d] = largest.position[d];
        report.worst_on_boundary = boundary_measure[largest.vertex] > 0;
        s << "; largest residual " << largest.norm / std::max(last_residual_norms[2], 1e-300)
          << " of the force scale at node " << largest.vertex << " (x = " << largest.position << ", "
          << (report.worst_on_boundary ? "boundary" : "interior") << ")";
      }
    report.failure = s.str();
  }

  template <int dim>
  double
  MixedMechanics<dim>::tangent_check(double t_n, double dt, const MechanicalBoundaryConditions<dim> &bc,
                                     const NodalContribution<dim> *contact, double eps)
  {
    std::string failure;
    assemble(bc, contact, t_n, dt, true, failure);
    dealii::Vector<double> v(solution.size()), Kv(solution.size()), rp, rm;
    for (unsigned int i = 0; i < v.size(); ++i)
      v(i) = std::sin(1.0 + 7.3 * i);
    // Scale so that displacement and pressure parts are comparable.
    double umax = 0, pmax = 0;
    for (const auto &vd : vertex_to_dof)
      {
        for (unsigned int d = 0; d < dim; ++d)
          umax = std::max(umax, std::abs(solution(vd[d])));
        pmax = std::max(pmax, std::abs(solution(vd[dim])));
      }
    for (const auto &vd : vertex_to_dof)
      {
        for (unsigned int d = 0; d < dim; ++d)
          v(vd[d]) *= std::max(umax, 1e-9);
        v(vd[dim]) *= std::max(pmax, 1.0);
      }
    constraints.set_zero(v);
    TrilinosWrappers::MPI::Vector tv(complete_index_set(v.size()), MPI_COMM_SELF), tKv(tv);
    tv = v;
    matrix.vmult(tKv, tv);
    Kv = tKv;
    const dealii::Vector<double> x0 = solution;
    solution.add(eps, v);
    assemble(bc, contact, t_n, dt, false, failure);
    rp = residual;
    solution = x0;
    solution.add(-eps, v);
    assemble(bc, contact, t_n, dt, false, failure);
    rm       = residual;
    solution = x0;
    dealii::Vector<double> fd = rp;
    fd -= rm;
    fd /= 2 * eps;
    constraints.set_zero(fd);
    constraints.set_zero(Kv);
    fd -= Kv;
    return fd.l2_norm() / Kv.l2_norm();
  }

  template NewtonReport MixedMechanics<2>::solve_step(double, double, const MechanicalBoundaryConditions<2> &,
                                                      const NodalContribution<2> *);
  template NewtonReport MixedMechanics<3>::solve_step(double, double, const MechanicalBoundaryConditions<3> &,
                                                      const NodalContribution<3> *);
  template double MixedMechanics<2>::tangent_check(double, double, const MechanicalBoundaryConditions<2> &,
                                                   const NodalContribution<2> *, double);
  template double MixedMechanics<3>::tangent_check(double, double, const MechanicalBoundaryConditions<3> &,
                                                   const NodalContribution<3> *, double);
} // namespace pfem_cut
