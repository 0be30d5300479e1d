#include <pfem_cut/base/input_error.h>
#include <pfem_cut/geometry/simplex_quadrature.h>
#include <pfem_cut/thermal/heat_equation.h>

#include <deal.II/base/timer.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/lac/full_matrix.h>
#include <deal.II/lac/solver_bicgstab.h>
#include <deal.II/lac/solver_control.h>
#include <deal.II/lac/trilinos_vector.h>

#include <Epetra_CrsMatrix.h>
#include <Epetra_Vector.h>

#include <cmath>
#include <sstream>

namespace pfem_cut
{
  std::vector<double>
  heat_source_from_states(const std::vector<MaterialState> &states, double chi)
  {
    // Eq. 5: D_int = χ σ_y ξ̇, with σ_y and ξ̇ = Δξ/Δt of the converged
    // return mapping (MaterialState::plastic_power()). Constant over the
    // thermal step, as the staggered scheme of Section 2.3 prescribes.
    std::vector<double> d(states.size());
    for (std::size_t k = 0; k < states.size(); ++k)
      d[k] = chi * states[k].plastic_power();
    return d;
  }

  template <int dim>
  HeatEquation<dim>::HeatEquation(const ThermalParameters &parameters)
    : parameters(parameters)
    , material(std::make_shared<ConstantThermalMaterial>(parameters.heat_capacity, parameters.conductivity))
    , fe(1)
    , mapping(FE_SimplexP<dim>(1))
    // Identical to MixedMechanics: the heat source arrives at these points.
    , quadrature(2)
    , face_quadrature(2)
  {}

  template <int dim>
  void
  HeatEquation<dim>::set_material(std::shared_ptr<const ThermalMaterial> m)
  {
    AssertThrow(m != nullptr, ExcMessage("HeatEquation::set_material: null material"));
    material = std::move(m);
  }

  template <int dim>
  void
  HeatEquation<dim>::setup(const Triangulation<dim> &t)
  {
    tria = &t;
    dof_handler.reinit(t);
    dof_handler.distribute_dofs(fe);

    // P1: one DoF per vertex, so vertex temperatures (the particles' nodal
    // variable, Section 3) map one-to-one to DoFs.
    vertex_to_dof.assign(t.n_vertices(), numbers::invalid_dof_index);
    for (const auto &cell : dof_handler.active_cell_iterators())
      for (const unsigned int v : cell->vertex_indices())
        vertex_to_dof[cell->vertex_index(v)] = cell->vertex_dof_index(v, 0);

    // Γ_Dθ (Eq. 2): the vertices of faces with a prescribed temperature.
    dirichlet.clear();
    constraints.clear();
    if (!parameters.prescribed_temperature.empty())
      {
        std::vector<bool> seen(dof_handler.n_dofs(), false);
        for (const auto &cell : dof_handler.active_cell_iterators())
          for (const unsigned int f : cell->face_indices())
            if (cell->face(f)->at_boundary())
              {
                const auto it = parameters.prescribed_temperature.find(cell->face(f)->boundary_id());
                if (it == parameters.prescribed_temperature.end())
                  continue;
                for (const unsigned int v : cell->face(f)->vertex_indices())
                  {
                    const types::global_dof_index d = cell->face(f)->vertex_dof_index(v, 0);
                    if (!seen[d])
                      {
                        seen[d] = true;
                        dirichlet.emplace_back(d, it->second);
                        constraints.add_line(d);
                      }
                  }
              }
      }
    constraints.close();

    umfpack.reset();
    // The layout of the mechanics (one component): the matrix is written at
    // positions computed once per mesh. Dirichlet rows and columns stay in
    // the pattern and hold only their diagonal (assemble()).
    std::vector<unsigned int> component(fe.n_dofs_per_cell(), 0), node(fe.n_dofs_per_cell());
    for (unsigned int i = 0; i < node.size(); ++i)
      node[i] = i;
    layout.build(dof_handler, component, node, /*with_gather=*/false);
    layout.reinit_matrix(matrix);
    is_dirichlet.assign(dof_handler.n_dofs(), 0);
    for (const auto &[d, value] : dirichlet)
      is_dirichlet[d] = 1;
    theta.reinit(dof_handler.n_dofs());
    theta_old.reinit(dof_handler.n_dofs());
    residual.reinit(dof_handler.n_dofs());
  }

  template <int dim>
  double
  HeatEquation<dim>::assemble(double dt, const std::vector<double> &source, const SourceModel *source_model,
                              const std::vector<double> *jacobian, bool with_matrix, double &heat_generated,
                              double &heat_lost, double &round_off)
  {
    const unsigned int nq  = quadrature.size();
    const unsigned int dpc = fe.n_dofs_per_cell();
    // Affine P1 simplices: shape values are those of the reference cell,
    // gradients constant per cell (as in MixedMechanics); no FEValues.
    const auto N_ref = p1_shape_table(quadrature);

    // Everything the loops touch is allocated here, once per assembly.
    FullMatrix<double>                   cell_matrix(dpc, dpc);
    dealii::Vector<double>               cell_rhs(dpc), cell_scale(dpc), cell_level(dpc);
    std::vector<types::global_dof_index> dofs(dpc);
    std::vector<double>                  N(dpc), th(dpc), th_old(dpc), D_node(dpc), dD_node(dpc);
    std::vector<Tensor<1, dim>>          G(dpc);
    dealii::Vector<double>               scale(dof_handler.n_dofs()), level(dof_handler.n_dofs());

    const bool   lumped = parameters.lumped_capacity;
    const double inv_dt = 1.0 / dt;
    heat_generated = heat_lost = 0.0;
    residual = 0;
    double *values = nullptr;
    if (with_matrix)
      {
        matrix = 0;
        int *row_ptr = nullptr, *cols = nullptr;
        const_cast<Epetra_CrsMatrix &>(matrix.trilinos_matrix()).ExtractCrsDataPointers(row_ptr, cols, values);
      }
    // A cell's (or its face's) matrix into the CSR values; a Dirichlet row
    // or column gets only its diagonal, and its residual is zero, so the
    // Newton correction vanishes there.
    auto add_matrix = [&](const unsigned int cell_index) {
      const unsigned int *position = layout.cell_positions(cell_index);
      for (unsigned int i = 0; i < dpc; ++i)
        for (unsigned int j = 0; j < dpc; ++j)
          if (i == j || !(is_dirichlet[dofs[i]] || is_dirichlet[dofs[j]]))
            values[position[i * dpc + j]] += cell_matrix(i, j);
    };

    for (const auto &cell : dof_handler.active_cell_iterators())
      {
        cell->get_dof_indices(dofs);
        // P1: DoF i is vertex i.
        const double abs_det = std::abs(p1_shape_gradients<dim>(cell, G));
        for (unsigned int i = 0; i < dpc; ++i)
          {
            th[i]     = theta(dofs[i]);
            th_old[i] = theta_old(dofs[i]);
          }
        cell_matrix = 0;
        cell_rhs    = 0;
        cell_scale  = 0;
        cell_level  = 0;
        const unsigned int c0 = cell->active_cell_index() * nq;

        for (unsigned int q = 0; q < nq; ++q)
          {
            double         t = 0, t_old = 0;
            Tensor<1, dim> grad_t;
            for (unsigned int i = 0; i < dpc; ++i)
              {
                N[i] = N_ref[q][i];
                t += N[i] * th[i];
                t_old += N[i] * th_old[i];
                grad_t += G[i] * th[i];
              }
            // dV on the current mesh x_{n+1}; capacity and source per unit
            // reference volume dV/J if J is given (ρ = ρ0/J).
            const double w  = quadrature.weight(q) * abs_det;
            const double w0 = jacobian ? w / (*jacobian)[c0 + q] : w;
            // A temperature-dependent source is evaluated at θ_q, or, with
            // the lumped capacity, at each row's own nodal θ_i (nodal
            // quadrature of the reaction-like term, as for the capacity):
            // then D_i → 0 as θ_i → T_melt bounds the nodal temperatures,
            // not only those at the quadrature points.
            double       dD = 0.0; // ∂D/∂θ of a temperature-dependent source
            const double D  = source_model ? (*source_model)(c0 + q, t, dD) : source.empty() ? 0.0 : source[c0 + q];
            const bool   nodal_source = lumped && source_model;
            for (unsigned int i = 0; nodal_source && i < dpc; ++i)
              D_node[i] = (*source_model)(c0 + q, th[i], dD_node[i]);
            const double c  = material->capacity(t);
            const double dc = material->capacity_derivative(t);
            const double k  = material->conductivity(t);
            const double dk = material->conductivity_derivative(t);
            if (nodal_source)
              for (unsigned int i = 0; i < dpc; ++i)
                heat_generated += N[i] * D_node[i] * w0 * dt;
            else
              heat_generated += D * w0 * dt;

            for (unsigned int i = 0; i < dpc; ++i)
              {
                // F_θ,dyn of Eq. 4 with θ̇ ≈ (θ − θ_n)/Δt (backward Euler).
                const double cap = lumped ? N[i] * c * (th[i] - th_old[i]) * inv_dt * w0
                                          : N[i] * c * (t - t_old) * inv_dt * w0;
                // −F_θ,int of Eq. 4: ∫ ∇N·k∇θ (q = −k∇θ) and the plastic heat.
                const double cond = k * (G[i] * grad_t) * w;
                const double src  = N[i] * (nodal_source ? D_node[i] : D) * w0;
                cell_rhs(i) += cap + cond - src;
                cell_scale(i) += std::abs(cap) + std::abs(cond) + std::abs(src);
                cell_level(i) += N[i] * c * std::abs(t) * inv_dt * w0;
                if (!with_matrix)
                  continue;
                for (unsigned int j = 0; j < dpc; ++j)
                  {
                    // Exact dR_i/dθ_j, including the θ-dependence of ρc and k.
                    double kij;
                    if (lumped)
                      kij = N[i] * ((i == j ? c : 0.0) + dc * N[j] * (th[i] - th_old[i])) * inv_dt * w0;
                    else
                      kij = N[i] * (c * N[j] + dc * N[j] * (t - t_old)) * inv_dt * w0;
                    kij += (k * (G[i] * G[j]) + dk * N[j] * (G[i] * grad_t)) * w;
                    kij -= nodal_source ? (i == j ? N[i] * dD_node[i] * w0 : 0.0) : N[i] * dD * N[j] * w0;
                    cell_matrix(i, j) += kij;
                  }
              }
          }
        if (with_matrix)
          add_matrix(cell->active_cell_index());
        constraints.distribute_local_to_global(cell_rhs, dofs, residual);
        for (unsigned int i = 0; i < dpc; ++i)
          {
            scale(dofs[i]) += cell_scale(i);
            level(dofs[i]) += cell_level(i);
          }
      }

    // F_θ,ext of Eq. 4 on Γ_Nθ: prescribed flux q̄ = q·n and convection
    // q·n = h(θ − T∞). Everything else is adiabatic (no term at all).
    if (!parameters.prescribed_flux.empty() || !parameters.convection.empty())
      {
        std::vector<std::array<double, dim + 1>> N_face(face_quadrature.size());
        std::vector<double>                      JxW_face(face_quadrature.size());
        for (const auto &cell : dof_handler.active_cell_iterators())
          for (const unsigned int f : cell->face_indices())
            {
              if (!cell->face(f)->at_boundary())
                continue;
              const types::boundary_id id = cell->face(f)->boundary_id();
              const auto qf = parameters.prescribed_flux.find(id);
              const auto hc = parameters.convection.find(id);
              const bool has_q = qf != parameters.prescribed_flux.end();
              const bool has_h = hc != parameters.convection.end();
              if (!has_q && !has_h)
                continue;
              p1_face_values<dim>(cell, f, face_quadrature, N_face, JxW_face);
              cell->get_dof_indices(dofs);
              cell_matrix = 0;
              cell_rhs    = 0;
              cell_scale  = 0;
              for (unsigned int q = 0; q < face_quadrature.size(); ++q)
                {
                  double t = 0;
                  for (unsigned int i = 0; i < dpc; ++i)
                    {
                      N[i] = N_face[q][i]; // FE_SimplexP(1): DoF i sits at vertex i
                      t += N[i] * theta(dofs[i]);
                    }
                  const double w     = JxW_face[q];
                  const double q_out = (has_q ? qf->second : 0.0) + (has_h ? hc->second.h * (t - hc->second.T_inf) : 0.0);
                  heat_lost += q_out * w * dt;
                  for (unsigned int i = 0; i < dpc; ++i)
                    {
                      cell_rhs(i) += N[i] * q_out * w;
                      cell_scale(i) += std::abs(N[i] * q_out * w);
                      if (with_matrix && has_h)
                        for (unsigned int j = 0; j < dpc; ++j)
                          cell_matrix(i, j) += hc->second.h * N[i] * N[j] * w;
                    }
                }
              if (with_matrix)
                add_matrix(cell->active_cell_index());
              constraints.distribute_local_to_global(cell_rhs, dofs, residual);
              for (unsigned int i = 0; i < dpc; ++i)
                scale(dofs[i]) += cell_scale(i);
            }
      }

    // Γ_Dθ rows are satisfied exactly (θ = θ̄ there): they belong neither to
    // the residual nor to its scale.
    for (const auto &[d, value] : dirichlet)
      {
        (void)value;
        scale(d)    = 0;
        level(d)    = 0;
        residual(d) = 0;
      }
    round_off = 1e-14 * level.l2_norm();
    return scale.l2_norm();
  }

  namespace
  {
    /// The CSR matrix of a serial Trilinos matrix as an operator for deal.II's
    /// solvers, and its Jacobi preconditioner.
    struct CsrOperator
    {
      const int    *row_ptr;
      const int    *cols;
      const double *values;
      void
      vmult(dealii::Vector<double> &y, const dealii::Vector<double> &x) const
      {
        for (unsigned int r = 0; r < y.size(); ++r)
          {
            double sum = 0;
            for (int k = row_ptr[r]; k < row_ptr[r + 1]; ++k)
              sum += values[k] * x(cols[k]);
            y(r) = sum;
          }
      }
    };
    struct InverseDiagonal
    {
      dealii::Vector<double> inverse;
      void
      vmult(dealii::Vector<double> &y, const dealii::Vector<double> &x) const
      {
        for (unsigned int r = 0; r < y.size(); ++r)
          y(r) = inverse(r) * x(r);
      }
    };
  } // namespace

  template <int dim>
  void
  HeatEquation<dim>::solve_linear(dealii::Vector<double> &delta)
  {
    // Backward Euler at the time steps of cutting makes the capacity term
    // dominate: ρc h²/Δt ≫ k, so the matrix is nearly diagonal and
    // Jacobi-preconditioned BiCGStab (it is not symmetric for θ-dependent
    // k) converges in a few iterations, at a fraction of the cost of a
    // factorization. Where it does not (large Δt, fine meshes), UMFPACK on
    // the same CSR arrays, symbolic factorization kept per mesh.
    Epetra_CrsMatrix &A = const_cast<Epetra_CrsMatrix &>(matrix.trilinos_matrix());
    int              *row_ptr = nullptr, *cols = nullptr;
    double           *values  = nullptr;
    A.ExtractCrsDataPointers(row_ptr, cols, values);
    dealii::Vector<double> b(residual);
    b *= -1.0;
    delta = 0;
    if (b.l2_norm() == 0)
      return;
    const CsrOperator op{row_ptr, cols, values};
    InverseDiagonal   jacobi;
    jacobi.inverse.reinit(b.size());
    bool diagonal_ok = true;
    for (unsigned int r = 0; r < b.size(); ++r)
      {
        const double d    = values[layout.diagonal(r)];
        diagonal_ok       = diagonal_ok && d > 0;
        jacobi.inverse(r) = d > 0 ? 1.0 / d : 1.0;
      }
    if (diagonal_ok)
      try
        {
          SolverControl control(max_linear_iterations, 1e-12 * b.l2_norm(), false, false);
          SolverBicgstab<dealii::Vector<double>> bicgstab(control);
          bicgstab.solve(op, delta, b, jacobi);
          ++iterative_solves;
          return;
        }
      catch (const SolverControl::NoConvergence &)
        {
          delta = 0;
        }
    ++direct_solves;
    umfpack.solve(A, b.begin(), delta.begin(), "heat equation");
  }

  template <int dim>
  ThermalReport
  HeatEquation<dim>::solve(double dt, const std::vector<double> &heat_source_qp, std::vector<double> &vertex_temperature,
                           const std::vector<double> *jacobian_qp)
  {
    return solve_with(dt, heat_source_qp, nullptr, vertex_temperature, jacobian_qp);
  }

  template <int dim>
  ThermalReport
  HeatEquation<dim>::solve_with_source_model(double dt, const SourceModel &heat_source,
                                             std::vector<double> &vertex_temperature,
                                             const std::vector<double> *jacobian_qp)
  {
    return solve_with(dt, {}, &heat_source, vertex_temperature, jacobian_qp);
  }

  template <int dim>
  ThermalReport
  HeatEquation<dim>::solve_with(double dt, const std::vector<double> &heat_source_qp, const SourceModel *source_model,
                                std::vector<double> &vertex_temperature, const std::vector<double> *jacobian_qp)
  {
    AssertThrow(tria != nullptr, ExcMessage("HeatEquation::solve before setup()"));
    AssertThrow(dt > 0, ExcMessage("HeatEquation::solve: dt must be > 0"));
    const std::size_t n_qp = tria->n_active_cells() * quadrature.size();
    AssertThrow(heat_source_qp.empty() || heat_source_qp.size() == n_qp,
                ExcMessage("HeatEquation::solve: heat source has " + std::to_string(heat_source_qp.size()) +
                           " values, the mesh has " + std::to_string(n_qp) + " quadrature points"));
    AssertThrow(jacobian_qp == nullptr || jacobian_qp->size() == n_qp,
                ExcMessage("HeatEquation::solve: jacobian has the wrong size"));
    AssertThrow(vertex_temperature.size() == vertex_to_dof.size(),
                ExcMessage("HeatEquation::solve: " + std::to_string(vertex_temperature.size()) +
                           " vertex temperatures for " + std::to_string(vertex_to_dof.size()) + " vertices"));

    ThermalReport report;
    for (std::size_t v = 0; v < vertex_to_dof.size(); ++v)
      if (vertex_to_dof[v] != numbers::invalid_dof_index)
        theta_old(vertex_to_dof[v]) = vertex_temperature[v];
    // Initial guess θ_n, with the prescribed values on Γ_Dθ, so that every
    // Newton correction vanishes there.
    theta = theta_old;
    for (const auto &[d, value] : dirichlet)
      theta(d) = value;

    dealii::Vector<double> delta(theta.size());
    double                 increment = 1.0;
    for (unsigned int it = 0; it <= parameters.max_iterations; ++it)
      {
        Timer        timer;
        double       q_gen = 0, q_lost = 0, round_off = 0;
        const double scale = assemble(dt, heat_source_qp, source_model, jacobian_qp, true, q_gen, q_lost, round_off);
        report.assembly_seconds += timer.wall_time();
        const double r_abs = residual.l2_norm();
        // Relative to the magnitude of the terms; floored so that r < tol
        // also holds where the residual is at the round-off of the capacity
        // term ρcθ/Δt (nothing happens: uniform θ, no source, no flux, every
        // term is round-off and a purely relative measure means nothing).
        const double floor = round_off / parameters.residual_tolerance;
        const double r     = r_abs == 0 ? 0.0 : r_abs / std::max(scale, floor);
        report.residuals.push_back(r);
        report.heat_generated = q_gen;
        report.heat_lost      = q_lost;
        if (!std::isfinite(r))
          {
            report.failure = "heat equation: non-finite residual at Newton iteration " + std::to_string(it);
            return report;
          }
        // Converged on the residual, or after a correction at round-off.
        if (r < parameters.residual_tolerance || (it > 0 && increment < 1e-14))
          {
            report.converged  = true;
            report.iterations = it;
            for (std::size_t v = 0; v < vertex_to_dof.size(); ++v)
              if (vertex_to_dof[v] != numbers::invalid_dof_index)
                vertex_temperature[v] = theta(vertex_to_dof[v]);
            return report;
          }
        if (it == parameters.max_iterations)
          break;
        Timer solve_timer;
        solve_linear(delta);
        report.solve_seconds += solve_timer.wall_time();
        theta += delta;
        increment         = delta.linfty_norm() / std::max(theta.linfty_norm(), 1e-300);
        report.iterations = it + 1;
      }
    std::ostringstream s;
    s << "heat equation: Newton did not converge in " << parameters.max_iterations
      << " iterations (relative residual " << report.residuals.back() << ", tolerance "
      << parameters.residual_tolerance << ")";
    report.failure = s.str();
    return report;
  }

  template <int dim>
  void
  HeatEquation<dim>::to_dof_vector(const std::vector<double> &vertex_temperature, dealii::Vector<double> &out) const
  {
    out.reinit(dof_handler.n_dofs());
    for (std::size_t v = 0; v < vertex_to_dof.size(); ++v)
      if (vertex_to_dof[v] != numbers::invalid_dof_index)
        out(vertex_to_dof[v]) = vertex_temperature[v];
  }

  template <int dim>
  double
  HeatEquation<dim>::heat_content(const std::vector<double> &vertex_temperature) const
  {
    FEValues<dim>                        fe_values(mapping, fe, quadrature, update_values | update_JxW_values);
    std::vector<types::global_dof_index> dofs(fe.n_dofs_per_cell());
    dealii::Vector<double>               T;
    to_dof_vector(vertex_temperature, T);
    double e = 0;
    for (const auto &cell : dof_handler.active_cell_iterators())
      {
        fe_values.reinit(cell);
        cell->get_dof_indices(dofs);
        for (unsigned int q = 0; q < quadrature.size(); ++q)
          {
            double t = 0;
            for (unsigned int i = 0; i < dofs.size(); ++i)
              t += fe_values.shape_value(i, q) * T(dofs[i]);
            e += material->capacity(t) * t * fe_values.JxW(q);
          }
      }
    return e;
  }

  template class HeatEquation<2>;
  template class HeatEquation<3>;
} // namespace pfem_cut
