#include <pfem_cut/base/input_error.h>
#include <pfem_cut/geometry/simplex_quadrature.h>
#include <pfem_cut/base/mpi_ranks.h>
#include <pfem_cut/thermal/heat_equation.h>

#include <deal.II/base/timer.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/lac/full_matrix.h>
#include <deal.II/lac/solver_bicgstab.h>
#include <deal.II/lac/solver_control.h>
#include <deal.II/lac/trilinos_vector.h>

#include <Epetra_CrsMatrix.h>
#include <Epetra_Vector.h>

#include <algorithm>
#include <array>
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
    cells.clear();
    for (const auto &cell : dof_handler.active_cell_iterators())
      {
        cells.push_back(cell);
        for (const unsigned int v : cell->vertex_indices())
          vertex_to_dof[cell->vertex_index(v)] = cell->vertex_dof_index(v, 0);
      }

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
    nodal_capacity.reinit(dof_handler.n_dofs());
    nodal_source.reinit(dof_handler.n_dofs());
    source_share.reinit(dof_handler.n_dofs());
    source_share = 1.0;
  }

  /// The inputs and running sums of one assemble() call.
  template <int dim>
  struct HeatEquation<dim>::Assembly
  {
    Assembly(double dt, const std::vector<double> &source, const SourceModel *source_model,
             const std::vector<double> *jacobian, bool with_matrix, bool lumped, const Quadrature<dim> &rule,
             unsigned int n_dofs)
      : dt(dt), inv_dt(1.0 / dt), source(source), source_model(source_model), jacobian(jacobian),
        with_matrix(with_matrix), lumped(lumped), N_ref(p1_shape_table(rule)), scale(n_dofs), level(n_dofs)
    {}
    double                            dt, inv_dt;
    const std::vector<double>        &source;
    const SourceModel                *source_model;
    const std::vector<double>        *jacobian;
    bool                              with_matrix, lumped;
    /// P1 shape values at the quadrature points of the reference simplex.
    std::vector<std::array<double, dim + 1>> N_ref;
    /// The CSR values of the matrix (with_matrix only).
    double *values = nullptr;
    /// Per DoF: the residual scale (Σ of the magnitudes of all terms) and
    /// the capacity level ∫ρc|θ|N/Δt (round_off of assemble()).
    dealii::Vector<double> scale, level;
    double                 heat_generated = 0, heat_lost = 0;
  };

  /// One cell's (or face's) local system; allocated once per assemble().
  template <int dim>
  struct HeatEquation<dim>::CellScratch
  {
    CellScratch(unsigned int dpc, unsigned int n_face_points)
      : cell_matrix(dpc, dpc), cell_rhs(dpc), cell_scale(dpc), cell_level(dpc), dofs(dpc), N(dpc), th(dpc),
        th_old(dpc), D_node(dpc), dD_node(dpc), share(dpc), G(dpc), N_face(n_face_points), JxW_face(n_face_points)
    {}
    FullMatrix<double>                   cell_matrix;
    dealii::Vector<double>               cell_rhs, cell_scale, cell_level;
    std::vector<types::global_dof_index> dofs;
    /// Shape values at the point; θ_{n+1}, θ_n, a nodal source D_i, ∂D_i/∂θ
    /// and the share of the prescribed source kept at T_melt (source_share)
    /// at the cell's vertices; the constant ∇N_i.
    std::vector<double>         N, th, th_old, D_node, dD_node, share;
    std::vector<Tensor<1, dim>> G;
    /// P1 shape values and JxW at the face quadrature points.
    std::vector<std::array<double, dim + 1>> N_face;
    std::vector<double>                      JxW_face;

    void
    reset()
    {
      cell_matrix = 0;
      cell_rhs    = 0;
      cell_scale  = 0;
      cell_level  = 0;
    }
  };

  /// What the volume terms need at one quadrature point.
  template <int dim>
  struct HeatEquation<dim>::PointValues
  {
    double         t = 0, t_old = 0; ///< θ_{n+1}, θ_n
    Tensor<1, dim> grad_t;
    double         w = 0, w0 = 0;    ///< dV on x_{n+1}; dV/J (or dV) for capacity and source
    double         D = 0, dD = 0;    ///< heat source and ∂D/∂θ
    bool           nodal_source = false;
    double         c = 0, dc = 0, k = 0, dk = 0; ///< ρc, k and their θ-derivatives
  };

  template <int dim>
  double
  HeatEquation<dim>::assemble(double dt, const std::vector<double> &source, const SourceModel *source_model,
                              const std::vector<double> *jacobian, bool with_matrix, double &heat_generated,
                              double &heat_lost, double &round_off)
  {
    const unsigned int dpc = fe.n_dofs_per_cell();
    // Everything the loops touch is allocated here, once per assembly.
    // Affine P1 simplices: shape values are those of the reference cell,
    // gradients constant per cell (as in MixedMechanics); no FEValues.
    Assembly    as(dt, source, source_model, jacobian, with_matrix, parameters.lumped_capacity, quadrature,
                   dof_handler.n_dofs());
    CellScratch scratch(dpc, face_quadrature.size());
    residual = 0;
    if (with_matrix)
      {
        matrix = 0;
        int *row_ptr = nullptr, *cols = nullptr;
        const_cast<Epetra_CrsMatrix &>(matrix.trilinos_matrix()).ExtractCrsDataPointers(row_ptr, cols, as.values);
      }

    assemble_cells(as, scratch);

    // Γ_Dθ rows are satisfied exactly (θ = θ̄ there): they belong neither to
    // the residual nor to its scale.
    for (const auto &[d, value] : dirichlet)
      {
        (void)value;
        as.scale(d)  = 0;
        as.level(d)  = 0;
        residual(d) = 0;
      }
    heat_generated = as.heat_generated;
    heat_lost      = as.heat_lost;
    round_off      = 1e-14 * as.level.l2_norm();
    return as.scale.l2_norm();
  }

  template <int dim>
  void
  HeatEquation<dim>::assemble_cells(Assembly &as, CellScratch &scratch)
  {
    // This rank's cells (on one rank, and without a partition, every cell).
    const unsigned int dpc          = fe.n_dofs_per_cell();
    const auto         for_my_cells = [&](const auto &f) {
      if (partition)
        for (const unsigned int c : partition->my_cells())
          f(cells[c]);
      else
        for (const auto &cell : cells)
          f(cell);
    };
    for_my_cells([&](const typename DoFHandler<dim>::active_cell_iterator &cell) {
      integrate_cell(cell, as, scratch);
      add_local_system(cell->active_cell_index(), as, scratch);
      for (unsigned int i = 0; i < dpc; ++i)
        as.level(scratch.dofs[i]) += scratch.cell_level(i);
    });
    // F_θ,ext of Eq. 4 on Γ_Nθ: prescribed flux q̄ = q·n and convection
    // q·n = h(θ − T∞). Everything else is adiabatic (no term at all).
    if (!parameters.prescribed_flux.empty() || !parameters.convection.empty())
      for_my_cells([&](const typename DoFHandler<dim>::active_cell_iterator &cell) {
        for (const unsigned int f : cell->face_indices())
          if (cell->face(f)->at_boundary() && integrate_face(cell, f, as, scratch))
            add_local_system(cell->active_cell_index(), as, scratch);
      });
    if (!partition || !partition->distributed())
      return;
    const MPI_Comm comm = partition->communicator();
    for (dealii::Vector<double> *v : {&residual, &as.scale, &as.level})
      sum_over_ranks(v->begin(), v->size(), comm);
    double heat[2] = {as.heat_generated, as.heat_lost};
    sum_over_ranks(heat, 2, comm);
    as.heat_generated = heat[0];
    as.heat_lost      = heat[1];
    if (as.with_matrix)
      sum_over_ranks(as.values, layout.n_nonzeros(), comm);
  }

  template <int dim>
  void
  HeatEquation<dim>::add_local_system(unsigned int cell_index, Assembly &as, const CellScratch &scratch)
  {
    // The local matrix into the CSR values; a Dirichlet row or column gets
    // only its diagonal, and its residual is zero, so the Newton correction
    // vanishes there.
    const unsigned int dpc = fe.n_dofs_per_cell();
    const auto        &dofs = scratch.dofs;
    if (as.with_matrix)
      {
        const unsigned int *position = layout.cell_positions(cell_index);
        for (unsigned int i = 0; i < dpc; ++i)
          for (unsigned int j = 0; j < dpc; ++j)
            if (i == j || !(is_dirichlet[dofs[i]] || is_dirichlet[dofs[j]]))
              as.values[position[i * dpc + j]] += scratch.cell_matrix(i, j);
      }
    constraints.distribute_local_to_global(scratch.cell_rhs, dofs, residual);
    for (unsigned int i = 0; i < dpc; ++i)
      as.scale(dofs[i]) += scratch.cell_scale(i);
  }

  template <int dim>
  void
  HeatEquation<dim>::integrate_cell(const typename DoFHandler<dim>::active_cell_iterator &cell, Assembly &as,
                                    CellScratch &scratch) const
  {
    const unsigned int dpc = fe.n_dofs_per_cell();
    cell->get_dof_indices(scratch.dofs);
    // P1: DoF i is vertex i.
    const double abs_det = std::abs(p1_shape_gradients<dim>(cell, scratch.G));
    for (unsigned int i = 0; i < dpc; ++i)
      {
        scratch.th[i]     = theta(scratch.dofs[i]);
        scratch.th_old[i] = theta_old(scratch.dofs[i]);
        scratch.share[i]  = source_share(scratch.dofs[i]);
      }
    scratch.reset();
    const unsigned int c0 = cell->active_cell_index() * quadrature.size();
    for (unsigned int q = 0; q < quadrature.size(); ++q)
      {
        const PointValues pv = point_values(as, scratch, c0 + q, q, abs_det);
        add_point_terms(as, pv, scratch);
      }
  }

  template <int dim>
  typename HeatEquation<dim>::PointValues
  HeatEquation<dim>::point_values(Assembly &as, CellScratch &scratch, std::size_t k_q, unsigned int q,
                                  double abs_det) const
  {
    const unsigned int dpc = fe.n_dofs_per_cell();
    PointValues        pv;
    for (unsigned int i = 0; i < dpc; ++i)
      {
        scratch.N[i] = as.N_ref[q][i];
        pv.t += scratch.N[i] * scratch.th[i];
        pv.t_old += scratch.N[i] * scratch.th_old[i];
        pv.grad_t += scratch.G[i] * scratch.th[i];
      }
    // dV on the current mesh x_{n+1}; capacity and source per unit
    // reference volume dV/J if J is given (ρ = ρ0/J).
    pv.w  = quadrature.weight(q) * abs_det;
    pv.w0 = as.jacobian ? pv.w / (*as.jacobian)[k_q] : pv.w;
    // A temperature-dependent source is evaluated at θ_q, or, with the
    // lumped capacity, at each row's own nodal θ_i (nodal quadrature of the
    // reaction-like term, as for the capacity): then D_i → 0 as θ_i → T_melt
    // bounds the nodal temperatures, not only those at the quadrature points.
    pv.D = as.source_model ? (*as.source_model)(k_q, pv.t, pv.dD) : as.source.empty() ? 0.0 : as.source[k_q];
    pv.nodal_source = as.lumped && as.source_model;
    for (unsigned int i = 0; pv.nodal_source && i < dpc; ++i)
      scratch.D_node[i] = (*as.source_model)(k_q, scratch.th[i], scratch.dD_node[i]);
    pv.c  = material->capacity(pv.t);
    pv.dc = material->capacity_derivative(pv.t);
    pv.k  = material->conductivity(pv.t);
    pv.dk = material->conductivity_derivative(pv.t);
    if (pv.nodal_source)
      for (unsigned int i = 0; i < dpc; ++i)
        as.heat_generated += scratch.N[i] * scratch.D_node[i] * pv.w0 * as.dt;
    else
      as.heat_generated += pv.D * pv.w0 * as.dt;
    return pv;
  }

  template <int dim>
  void
  HeatEquation<dim>::add_point_terms(const Assembly &as, const PointValues &pv, CellScratch &scratch) const
  {
    const unsigned int dpc = fe.n_dofs_per_cell();
    const auto        &N = scratch.N, &th = scratch.th, &th_old = scratch.th_old, &G = scratch.G;
    const double       inv_dt = as.inv_dt, w = pv.w, w0 = pv.w0, c = pv.c, dc = pv.dc;
    for (unsigned int i = 0; i < dpc; ++i)
      {
        // F_θ,dyn of Eq. 4 with θ̇ ≈ (θ − θ_n)/Δt (backward Euler).
        const double cap = as.lumped ? N[i] * c * (th[i] - th_old[i]) * inv_dt * w0
                                     : N[i] * c * (pv.t - pv.t_old) * inv_dt * w0;
        // −F_θ,int of Eq. 4: ∫ ∇N·k∇θ (q = −k∇θ) and the plastic heat (a
        // prescribed source scaled by the row's share kept at T_melt).
        const double cond = pv.k * (G[i] * pv.grad_t) * w;
        const double src  = N[i] * (pv.nodal_source ? scratch.D_node[i] : pv.D * scratch.share[i]) * w0;
        scratch.cell_rhs(i) += cap + cond - src;
        scratch.cell_scale(i) += std::abs(cap) + std::abs(cond) + std::abs(src);
        scratch.cell_level(i) += N[i] * c * std::abs(pv.t) * inv_dt * w0;
        if (!as.with_matrix)
          continue;
        for (unsigned int j = 0; j < dpc; ++j)
          {
            // Exact dR_i/dθ_j, including the θ-dependence of ρc and k.
            double kij;
            if (as.lumped)
              kij = N[i] * ((i == j ? c : 0.0) + dc * N[j] * (th[i] - th_old[i])) * inv_dt * w0;
            else
              kij = N[i] * (c * N[j] + dc * N[j] * (pv.t - pv.t_old)) * inv_dt * w0;
            kij += (pv.k * (G[i] * G[j]) + pv.dk * N[j] * (G[i] * pv.grad_t)) * w;
            kij -= pv.nodal_source ? (i == j ? N[i] * scratch.dD_node[i] * w0 : 0.0) : N[i] * pv.dD * N[j] * w0;
            scratch.cell_matrix(i, j) += kij;
          }
      }
  }

  template <int dim>
  bool
  HeatEquation<dim>::integrate_face(const typename DoFHandler<dim>::active_cell_iterator &cell, unsigned int f,
                                    Assembly &as, CellScratch &scratch) const
  {
    const types::boundary_id id    = cell->face(f)->boundary_id();
    const auto               qf    = parameters.prescribed_flux.find(id);
    const auto               hc    = parameters.convection.find(id);
    const bool               has_q = qf != parameters.prescribed_flux.end();
    const bool               has_h = hc != parameters.convection.end();
    if (!has_q && !has_h)
      return false;
    const unsigned int dpc = fe.n_dofs_per_cell();
    const auto &N_face = scratch.N_face, &JxW_face = scratch.JxW_face;
    p1_face_values<dim>(cell, f, face_quadrature, scratch.N_face, scratch.JxW_face);
    cell->get_dof_indices(scratch.dofs);
    scratch.reset();
    for (unsigned int q = 0; q < face_quadrature.size(); ++q)
      {
        double t = 0;
        for (unsigned int i = 0; i < dpc; ++i)
          {
            scratch.N[i] = N_face[q][i]; // FE_SimplexP(1): DoF i sits at vertex i
            t += scratch.N[i] * theta(scratch.dofs[i]);
          }
        const double w     = JxW_face[q];
        const double q_out = (has_q ? qf->second : 0.0) + (has_h ? hc->second.h * (t - hc->second.T_inf) : 0.0);
        as.heat_lost += q_out * w * as.dt;
        for (unsigned int i = 0; i < dpc; ++i)
          {
            scratch.cell_rhs(i) += scratch.N[i] * q_out * w;
            scratch.cell_scale(i) += std::abs(scratch.N[i] * q_out * w);
            if (as.with_matrix && has_h)
              for (unsigned int j = 0; j < dpc; ++j)
                scratch.cell_matrix(i, j) += hc->second.h * scratch.N[i] * scratch.N[j] * w;
          }
      }
    return true;
  }

  template <int dim>
  void
  HeatEquation<dim>::nodal_capacity_and_source(const std::vector<double> &source, const std::vector<double> *jacobian)
  {
    // The lumped capacity m_i = Σ_q N_i ρc(θ_n,q) w0_q is the row sum of the
    // consistent one too, so Σ m_i θ_i = ∫ρcθ dV for either (constant ρc):
    // the heat a node gains or loses is m_i Δθ_i in both cases.
    const std::vector<std::array<double, dim + 1>> N = p1_shape_table(quadrature);
    std::vector<types::global_dof_index>           dofs(fe.n_dofs_per_cell());
    std::vector<Tensor<1, dim>>                    G(fe.n_dofs_per_cell());
    nodal_capacity = 0;
    nodal_source   = 0;
    for (const auto &cell : dof_handler.active_cell_iterators())
      {
        cell->get_dof_indices(dofs);
        const double       abs_det = std::abs(p1_shape_gradients<dim>(cell, G));
        const unsigned int c0      = cell->active_cell_index() * quadrature.size();
        for (unsigned int q = 0; q < quadrature.size(); ++q)
          {
            const double w0 = quadrature.weight(q) * abs_det / (jacobian ? (*jacobian)[c0 + q] : 1.0);
            double       t  = 0;
            for (unsigned int i = 0; i < dofs.size(); ++i)
              t += N[q][i] * theta_old(dofs[i]);
            const double c = material->capacity(t);
            const double D = source.empty() ? 0.0 : source[c0 + q];
            for (unsigned int i = 0; i < dofs.size(); ++i)
              {
                nodal_capacity(dofs[i]) += N[q][i] * c * w0;
                nodal_source(dofs[i]) += N[q][i] * D * w0;
              }
          }
      }
  }

  template <int dim>
  double
  HeatEquation<dim>::clip_source_at_melting(double dt)
  {
    // Adiabatic heating of node i in one lumped step is Δθ_i = f_i Δt / m_i;
    // f_i ≤ m_i (T_melt − θ_i^n)/Δt keeps θ_i^{n+1} ≤ T_melt where conduction
    // only evens out (discrete maximum principle, doc/thermal.md). The rest
    // would melt the node: latent heat, which the model does not represent,
    // and which Johnson–Cook's 1 − θ*ᵐ (σ_y → 0 at T_melt) would not have
    // produced in an implicit step: the clip is that limit of D(θ_{n+1}).
    double clipped = 0;
    for (unsigned int i = 0; i < nodal_source.size(); ++i)
      {
        const double room = std::max(0.0, nodal_capacity(i) * (melting_temperature - theta_old(i)) / dt);
        if (is_dirichlet[i] || !(nodal_source(i) > room))
          continue;
        source_share(i) = room / nodal_source(i);
        clipped += (nodal_source(i) - room) * dt;
      }
    return clipped;
  }

  template <int dim>
  double
  HeatEquation<dim>::lower_to_melting(unsigned int &lowered)
  {
    // Conduction obeys the maximum principle only on meshes whose P1
    // stiffness has no positive off-diagonal (2D: Delaunay with no obtuse
    // angle facing the boundary; 3D: no such guarantee), the consistent
    // capacity never; the PFEM mesh is Delaunay before the mechanical step
    // moves it. What is left above T_melt after the solve is taken out
    // here and booked with the clipped heat: the guard lowers θ, never adds.
    double removed = 0;
    lowered        = 0;
    for (unsigned int i = 0; i < theta.size(); ++i)
      if (!is_dirichlet[i] && theta(i) > melting_temperature)
        {
          removed += nodal_capacity(i) * (theta(i) - melting_temperature);
          theta(i) = melting_temperature;
          ++lowered;
        }
    return removed;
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
  void
  HeatEquation<dim>::check_solve_inputs(double dt, const std::vector<double> &heat_source_qp,
                                        const std::vector<double> &vertex_temperature,
                                        const std::vector<double> *jacobian_qp) const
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
  }

  template <int dim>
  ThermalReport
  HeatEquation<dim>::solve_with(double dt, const std::vector<double> &heat_source_qp, const SourceModel *source_model,
                                std::vector<double> &vertex_temperature, const std::vector<double> *jacobian_qp)
  {
    check_solve_inputs(dt, heat_source_qp, vertex_temperature, jacobian_qp);

    ThermalReport report;
    for (std::size_t v = 0; v < vertex_to_dof.size(); ++v)
      if (vertex_to_dof[v] != numbers::invalid_dof_index)
        theta_old(vertex_to_dof[v]) = vertex_temperature[v];
    // The bound at T_melt (set_melting_temperature()): the explicit source
    // is clipped per node before the solve; the θ-dependent one vanishes at
    // T_melt by itself (Johnson–Cook's 1 − θ*ᵐ) and is not touched.
    source_share       = 1.0;
    const bool bounded = std::isfinite(melting_temperature);
    if (bounded)
      {
        nodal_capacity_and_source(heat_source_qp, jacobian_qp);
        if (source_model == nullptr && !heat_source_qp.empty())
          report.heat_clipped_at_melting = clip_source_at_melting(dt);
      }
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
            if (bounded)
              report.heat_removed_above_melting = lower_to_melting(report.nodes_lowered_to_melting);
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
