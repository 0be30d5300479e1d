#include <pfem_cut/base/input_error.h>
#include <pfem_cut/geometry/simplex_quadrature.h>
#include <pfem_cut/linear_algebra/p1_csr_layout.h>
#include <pfem_cut/linear_algebra/umfpack_csr.h>
#include <pfem_cut/mechanics/mixed_mechanics.h>

#include <deal.II/base/timer.h>
#include <deal.II/base/parallel.h>
#include <deal.II/fe/fe_simplex_p.h>
#include <deal.II/fe/fe_values.h>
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
  void
  SolverParameters::declare_parameters(ParameterHandler &prm)
  {
    prm.enter_subsection("Solver");
    prm.declare_entry("Max Newton iterations", "25", Patterns::Integer(1),
                      "Newton-Raphson iterations before the step counts as failed.");
    prm.declare_entry("Residual tolerance", "1e-8", Patterns::Double(0),
                      "Relative residual: |R_u| / force scale and |R_p| / volume-change scale.");
    prm.declare_entry("Increment tolerance", "1e-6", Patterns::Double(0),
                      "Relative Newton correction |δu| / |Δu|.");
    prm.declare_entry("Linear solver", "umfpack", Patterns::Selection("umfpack|direct|gmres"),
                      "'umfpack': UMFPACK on the Trilinos matrix's CSR arrays (no copy), symbolic "
                      "factorization reused while the mesh stays; the fastest for 2D. 'direct': "
                      "Trilinos Amesos with MUMPS. 'gmres': Trilinos GMRES with ILU(1), for large 3D runs.");
    prm.declare_entry("Iterative tolerance", "1e-10", Patterns::Double(0),
                      "Relative tolerance of the GMRES solve.");
    prm.declare_entry("PPP alpha", "1", Patterns::Double(0),
                      "α of the Polynomial Pressure Projection term (α/μ)∫(N−Ñ)(N−Ñ)ᵀ (Eq. 4). "
                      "Dimensionless and mesh-independent; 1 as in Dohrmann & Bochev. 0 = no PPP.");
    prm.declare_entry("Extrapolate initial guess", "true", Patterns::Bool(),
                      "Start Newton from the last step's increment scaled by Δt_{n+1}/Δt_n.");
    prm.declare_entry("Threads", "0", Patterns::Integer(0),
                      "Threads of the cell assembly (TBB; results are bit-identical for any number). "
                      "0: all cores, or DEAL_II_NUM_THREADS if set.");
    prm.leave_subsection();
  }

  void
  SolverParameters::parse_parameters(ParameterHandler &prm)
  {
    prm.enter_subsection("Solver");
    max_iterations            = prm.get_integer("Max Newton iterations");
    residual_tolerance        = prm.get_double("Residual tolerance");
    increment_tolerance       = prm.get_double("Increment tolerance");
    linear_solver             = prm.get("Linear solver");
    iterative_tolerance       = prm.get_double("Iterative tolerance");
    ppp_alpha                 = prm.get_double("PPP alpha");
    extrapolate_initial_guess = prm.get_bool("Extrapolate initial guess");
    threads                   = prm.get_integer("Threads");
    prm.leave_subsection();
    require_input(residual_tolerance > 0, "Solver/Residual tolerance", "must be > 0");
    require_input(increment_tolerance > 0, "Solver/Increment tolerance", "must be > 0");
  }

  template <int dim>
  MixedMechanics<dim>::MixedMechanics(const ConstitutiveModel &model, const SolverParameters &parameters)
    : model(model)
    , parameters(parameters)
    , fe(FE_SimplexP<dim>(1), dim, FE_SimplexP<dim>(1), 1)
    , mapping(FE_SimplexP<dim>(1))
    , quadrature(2)
    , face_quadrature(2)
  {
    const unsigned int dpc = fe.n_dofs_per_cell();
    comp.resize(dpc);
    node.resize(dpc);
    for (unsigned int i = 0; i < dpc; ++i)
      {
        comp[i] = fe.system_to_component_index(i).first;
        node[i] = fe.system_to_component_index(i).second;
      }
    // Affine P1 simplices: shape values at the quadrature points are those
    // of the reference cell, gradients are constant per cell and JxW is
    // w_q·|det J_K|. Computing them directly is several times cheaper than
    // FEValues with MappingFE, which is generic in the mapping.
    N_ref = p1_shape_table(quadrature);

    // Entry (a1 b1 a2 b2) of the dim×dim block of c: raw entry P·6 + Q of a
    // SymmetricTensor<4,3>, P and Q the unrolled indices of the pairs (a1 b1)
    // and (a2 b2); and the 2𝕀 of c = c_dev − 2p𝕀.
    for (unsigned int a1 = 0; a1 < dim; ++a1)
      for (unsigned int b1 = 0; b1 < dim; ++b1)
        for (unsigned int a2 = 0; a2 < dim; ++a2)
          for (unsigned int b2 = 0; b2 < dim; ++b2)
            {
              const unsigned int e = ((a1 * dim + b1) * dim + a2) * dim + b2;
              const unsigned int P = SymmetricTensor<2, 3>::component_to_unrolled_index(TableIndices<2>(a1, b1));
              const unsigned int Q = SymmetricTensor<2, 3>::component_to_unrolled_index(TableIndices<2>(a2, b2));
              c_dev_raw_entry[e]   = P * 6 + Q;
              two_identity[e] = (a1 == a2 && b1 == b2 ? 1.0 : 0.0) + (a1 == b2 && b1 == a2 ? 1.0 : 0.0);
            }
  }

  template <int dim>
  MixedMechanics<dim>::~MixedMechanics() = default;

  template <int dim>
  void
  MixedMechanics<dim>::setup(Triangulation<dim> &t)
  {
    tria = &t;
    dof_handler.reinit(t);
    dof_handler.distribute_dofs(fe);

    const unsigned int n_vertices = t.n_vertices();
    vertex_to_dof.assign(n_vertices, {});
    for (const auto &cell : dof_handler.active_cell_iterators())
      for (const unsigned int v : cell->vertex_indices())
        for (unsigned int c = 0; c < n_components; ++c)
          vertex_to_dof[cell->vertex_index(v)][c] = cell->vertex_dof_index(v, c);

    boundary_measure.assign(n_vertices, 0.0);
    boundary_vertices_by_id.assign(256, {});
    std::vector<std::vector<bool>> seen(256);
    for (const auto &cell : t.active_cell_iterators())
      for (const unsigned int f : cell->face_indices())
        if (cell->face(f)->at_boundary())
          {
            const auto   face = cell->face(f);
            const double m    = face->measure();
            const unsigned int id = face->boundary_id();
            if (seen[id].empty())
              seen[id].assign(n_vertices, false);
            for (const unsigned int v : face->vertex_indices())
              {
                const unsigned int vi = face->vertex_index(v);
                boundary_measure[vi] += m / face->n_vertices();
                if (!seen[id][vi])
                  {
                    seen[id][vi] = true;
                    boundary_vertices_by_id[id].push_back(vi);
                  }
              }
          }

    update_contact_measure();

    double volume = 0;
    for (const auto &cell : t.active_cell_iterators())
      volume += cell->measure();
    length_scale = std::pow(volume / t.n_active_cells(), 1.0 / dim);

    umfpack.reset();
    // The tangent goes straight into the CSR arrays of the Trilinos matrix
    // at positions computed once per mesh (values change only in place).
    if (layout_prepared && layout.matches(dof_handler))
      ++layout_predictions_used;
    else
      {
        if (layout_prepared)
          ++layout_predictions_failed;
        layout.build(dof_handler, comp, node, /*with_gather=*/true);
        layout.reinit_matrix(matrix);
      }
    layout_prepared = false;
    constrained.assign(dof_handler.n_dofs(), 0);
    cells.assign(t.n_active_cells(), {});
    for (const auto &cell : dof_handler.active_cell_iterators())
      cells[cell->active_cell_index()] = cell;
    const unsigned int dpc = fe.n_dofs_per_cell();
    cell_matrices.assign(std::size_t(t.n_active_cells()) * dpc * dpc, 0.0);
    cell_residuals.assign(std::size_t(t.n_active_cells()) * dpc, 0.0);
    cell_volume_scales.assign(std::size_t(t.n_active_cells()) * dpc, 0.0);
    cell_volumes.assign(t.n_active_cells(), 0.0);
    cell_failures.assign(t.n_active_cells(), std::string());

    solution.reinit(dof_handler.n_dofs());
    residual.reinit(dof_handler.n_dofs());
    internal_force.reinit(dof_handler.n_dofs());
    cell_geometry_current = false;
    committed.assign(t.n_active_cells() * quadrature.size(), MaterialState());
    trial = committed;
    yield_memo.assign(committed.size(), StaticYieldMemo());
    vertex_du.assign(n_vertices, Tensor<1, dim>());
    vertex_p.assign(n_vertices, 0.0);
  }

  template <int dim>
  void
  MixedMechanics<dim>::prepare_layout(unsigned int n_vertices, const std::vector<unsigned int> &cell_vertices)
  {
    layout.predict(n_vertices, cell_vertices, n_components, comp, node, /*with_gather=*/true);
    layout.reinit_matrix(matrix);
    layout_prepared = true;
  }

  template <int dim>
  void
  MixedMechanics<dim>::update_contact_measure()
  {
    contact_measure = boundary_measure;
    if (interior_contact_measure > 0)
      for (double &m : contact_measure)
        if (!(m > 0))
          m = interior_contact_measure;
  }

  template <int dim>
  void
  MixedMechanics<dim>::set_interior_contact_measure(double m)
  {
    interior_contact_measure = m;
    update_contact_measure();
  }

  template <int dim>
  void
  MixedMechanics<dim>::set_temperature(const std::vector<double> *vertex_temperature, double uniform)
  {
    temperature         = vertex_temperature;
    uniform_temperature = uniform;
  }

  template <int dim>
  void
  MixedMechanics<dim>::make_constraints(double dt, const MechanicalBoundaryConditions<dim> &bc)
  {
    constraints.clear();
    prescribed.clear();
    constrained.assign(dof_handler.n_dofs(), 0);
    auto constrain = [&](unsigned int id, const std::array<bool, dim> &mask, const Tensor<1, dim> &value) {
      if (id >= boundary_vertices_by_id.size())
        return;
      for (const unsigned int v : boundary_vertices_by_id[id])
        for (unsigned int d = 0; d < dim; ++d)
          if (mask[d] && !constraints.is_constrained(vertex_to_dof[v][d]))
            {
              constraints.add_line(vertex_to_dof[v][d]);
              prescribed.emplace_back(vertex_to_dof[v][d], value[d]);
              constrained[vertex_to_dof[v][d]] = 1;
            }
    };
    // Fixed first, so that a vertex shared with a moving boundary stays put.
    for (const auto &[id, mask] : bc.fixed)
      constrain(id, mask, Tensor<1, dim>());
    for (const auto &[id, mv] : bc.velocity)
      constrain(id, mv.first, dt * mv.second);
    constraints.close();
  }

  template <int dim>
  struct MixedMechanics<dim>::CellScratch
  {
    std::array<double, dim + 1>                N{}, Nw_sum{};
    std::array<Tensor<1, dim>, dim + 1>        gx;
    std::array<double, dim * dim * dim * dim>  c_local{};
    std::array<std::array<double, dim + 1>, dim + 1> mass{}; ///< ∫N_a N_b dV_0

    StrainIncrement                            inc;
    StressResponse                             resp;
  };

  template <int dim>
  void
  MixedMechanics<dim>::assemble_cell(const typename DoFHandler<dim>::active_cell_iterator &cell,
                                     CellScratch                                         &scratch,
                                     double                                               dt,
                                     const Tensor<1, dim>                                &body_force,
                                     bool                                                 with_matrix)
  {
    const unsigned int nq  = quadrature.size();
    const unsigned int dpc = fe.n_dofs_per_cell();
    const unsigned int nv  = dim + 1;
    auto &N      = scratch.N;
    auto &Nw_sum = scratch.Nw_sum;
    auto &gx     = scratch.gx;
    auto &inc    = scratch.inc;
    auto &resp   = scratch.resp;
    inc.dt       = dt;

    const double kappa = model.bulk_modulus();
    const double mu    = model.shear_modulus();
    const double alpha = parameters.ppp_alpha;

    // This cell's slots of the per-cell results (disjoint: no locking).
    const unsigned int c        = cell->active_cell_index();
    double            *K        = &cell_matrices[std::size_t(c) * dpc * dpc];
    double            *cell_rhs = &cell_residuals[std::size_t(c) * dpc];
    std::string       &failure  = cell_failures[c];
    failure.clear();
    const CellGeometry &geometry = cell_geometry[c];
    std::array<types::global_dof_index, (dim + 1) * (dim + 1)> dofs;
    for (unsigned int i = 0; i < dpc; ++i)
      dofs[i] = vertex_to_dof[geometry.vertices[node[i]]][comp[i]];
    if (with_matrix)
      std::fill(K, K + dpc * dpc, 0.0);
    std::fill(cell_rhs, cell_rhs + dpc, 0.0);
    std::array<double, dim + 1> vscale{}; // per cell vertex

    // Geometry of the cell on x_n: the constant ∇_X N and det J_K.
    const double det_jacobian = geometry.det_jacobian;
    const auto  &gX           = geometry.grad_X;
    // Linear simplex: ∇Δu and hence f = 1 + ∇Δu are constant on the cell.
    Tensor<2, dim> grad_du;
    for (unsigned int a = 0; a < nv; ++a)
      {
        const auto &vd = vertex_to_dof[geometry.vertices[a]];
        for (unsigned int d = 0; d < dim; ++d)
          for (unsigned int e = 0; e < dim; ++e)
            grad_du[d][e] += solution(vd[d]) * gX[a][e];
      }
    const Tensor<2, dim> f_d = unit_symmetric_tensor<dim>() + grad_du;
    const double         j   = determinant(f_d);
    if (!(j > 0))
      {
        std::ostringstream s;
        s << "element inverted (det f = " << j << ") in cell " << cell->active_cell_index()
          << " near x = " << cell->center();
        failure = s.str();
        return;
      }
    const Tensor<2, dim> f_inv = invert(f_d);
    for (unsigned int a = 0; a < nv; ++a)
      gx[a] = gX[a] * f_inv; // (∇_x N)_j = (∇_X N)_k f⁻¹_kj
    inc.f = unit_symmetric_tensor<3>();
    for (unsigned int d = 0; d < dim; ++d)
      for (unsigned int e = 0; e < dim; ++e)
        inc.f[d][e] = f_d[d][e];
    // det f (f_33 = 1 in plane strain) and its −⅔ power, once per cell.
    inc.det_f        = j;
    inc.det_f_m23    = 1.0 / std::cbrt(j * j);
    inc.need_tangent = with_matrix;
    inc.plane_tangent = dim == 2; // c_sum reads the in-plane block only

    std::array<double, dim + 1> nodal_p, nodal_theta;
    for (unsigned int a = 0; a < nv; ++a)
      {
        const unsigned int v = geometry.vertices[a];
        nodal_p[a]           = solution(vertex_to_dof[v][dim]);
        nodal_theta[a]       = temperature ? (*temperature)[v] : uniform_temperature;
      }
    const unsigned int first_state = c * nq;

    // Quadrature: the constitutive update at each point. ∇N and f are
    // constant on the cell, so the displacement rows and the u–u and u–p
    // blocks need only the weighted sums Σ_q w_q c_q, Σ_q w_q τ_q and
    // Σ_q w_q N_b(q) (w_q = dV_0): the local matrix is formed once per cell,
    // not once per point. The p–p terms need ∫N_a N_b dV_0.
    auto &c_sum = scratch.c_local;
    auto &mass  = scratch.mass;
    c_sum.fill(0.0);
    for (auto &row : mass)
      row.fill(0.0);
    Nw_sum.fill(0.0);
    std::array<double, dim + 1> NJxW_sum{}; // ∫N_a dV_n, for the body force
    Tensor<2, dim>              tau_sum;
    double                      cell_vol = 0;
    for (unsigned int q = 0; q < nq; ++q)
      {
        for (unsigned int a = 0; a < nv; ++a)
          N[a] = N_ref[q][a];
        const double JxW = quadrature.weight(q) * std::abs(det_jacobian);
        double       p = 0, theta = 0;
        for (unsigned int a = 0; a < nv; ++a)
          {
            p += nodal_p[a] * N[a];
            theta += nodal_theta[a] * N[a];
          }
        inc.temperature     = theta;
        const unsigned int k = first_state + q;
        inc.memo             = &yield_memo[k];
        try
          {
            model.update(inc, committed[k], trial[k], resp);
          }
        catch (const std::exception &e)
          {
            std::ostringstream s;
            s << "constitutive update failed in cell " << c << " near x = " << cell->center() << ": " << e.what();
            failure = s.str();
            return;
          }

        const double lnJ = std::log(trial[k].J);
        const double w   = JxW / committed[k].J; // dV_0

        // τ = p 1 + s (Table 1 (iii)), restricted to the dim×dim block.
        for (unsigned int d = 0; d < dim; ++d)
          for (unsigned int e = 0; e < dim; ++e)
            tau_sum[d][e] += w * (resp.tau_dev[d][e] + (d == e ? p : 0.0));
        cell_vol += w;
        for (unsigned int a = 0; a < nv; ++a)
          {
            Nw_sum[a] += N[a] * w;
            NJxW_sum[a] += N[a] * JxW;
            // Pressure rows: ∫N_a (ln J − p/κ) dV_0; the p/κ part with the
            // mass matrix below.
            vscale[a] += N[a] * (std::abs(lnJ) + std::abs(p) / kappa) * w;
            for (unsigned int b = 0; b < nv; ++b)
              mass[a][b] += N[a] * N[b] * w;
          }
        for (unsigned int i = 0; i < dpc; ++i)
          if (comp[i] == dim)
            cell_rhs[i] += N[node[i]] * lnJ * w;

        if (!with_matrix)
          continue;
        // c = c_dev − 2p𝕀 on the dim×dim block, through the raw entries of
        // the symmetric rank-4 tensor (tables of the constructor).
        for (unsigned int e = 0; e < c_sum.size(); ++e)
          c_sum[e] += w * (resp.c_dev.access_raw_entry(c_dev_raw_entry[e]) - p * two_identity[e]);
      }
    cell_volumes[c] = cell_vol;

    // Displacement rows: ∫τ:∇N_a dV_0 − ∫N_a b dv.
    for (unsigned int i = 0; i < dpc; ++i)
      if (const unsigned int ci = comp[i]; ci < dim)
        {
          const unsigned int a = node[i];
          double             r = 0;
          for (unsigned int e = 0; e < dim; ++e)
            r += tau_sum[ci][e] * gx[a][e];
          cell_rhs[i] += r - body_force[ci] * NJxW_sum[a] * j;
        }

    if (with_matrix)
      for (unsigned int i = 0; i < dpc; ++i)
        {
          const unsigned int ci = comp[i], a = node[i];
          for (unsigned int jj = 0; jj < dpc; ++jj)
            {
              const unsigned int cj = comp[jj], b = node[jj];
              double             kij = 0;
              if (ci < dim && cj < dim)
                {
                  // Material part ∇N_a c ∇N_b, c = c_dev − 2p𝕀; geometric
                  // part δ_ij ∇N_a·τ·∇N_b.
                  for (unsigned int l = 0; l < dim; ++l)
                    for (unsigned int n = 0; n < dim; ++n)
                      kij += gx[a][l] * c_sum[((ci * dim + l) * dim + cj) * dim + n] * gx[b][n];
                  if (ci == cj)
                    kij += gx[a] * (tau_sum * gx[b]);
                }
              else if (ci < dim && cj == dim)
                kij = gx[a][ci] * Nw_sum[b];
              else if (ci == dim && cj < dim)
                kij = Nw_sum[a] * gx[b][cj];
              else
                continue; // p–p: below
              K[i * dpc + jj] = kij;
            }
        }

    // PPP (Section 2.2): −(α/μ) ∫_e (N−Ñ)(p−p̃), Ñ the element mean, via
    // ∫(N_a−Ñ_a)(p−p̃) = ∫N_a p − (∫N_a)(∫p)/|e| with P1 p = Σ p_b N_b.
    const double ppp_scale = alpha / mu;
    for (unsigned int i = 0; i < dpc; ++i)
      if (comp[i] == dim)
        for (unsigned int jj = 0; jj < dpc; ++jj)
          if (comp[jj] == dim)
            {
              const unsigned int a = node[i], b = node[jj];
              const double       k_ab =
                -mass[a][b] / kappa - ppp_scale * (mass[a][b] - Nw_sum[a] * Nw_sum[b] / cell_vol);
              cell_rhs[i] += k_ab * nodal_p[b];
              if (with_matrix)
                K[i * dpc + jj] += k_ab;
            }

    // Constrained DoFs: their rows and columns hold only the diagonal 1 that
    // assemble() sets (the Δu there is prescribed).
    if (with_matrix)
      for (unsigned int i = 0; i < dpc; ++i)
        if (constrained[dofs[i]])
          for (unsigned int jj = 0; jj < dpc; ++jj)
            K[i * dpc + jj] = K[jj * dpc + i] = 0.0;
    for (unsigned int i = 0; i < dpc; ++i)
      cell_volume_scales[std::size_t(c) * dpc + i] = comp[i] == dim ? vscale[node[i]] : 0.0;
  }

  template <int dim>
  double
  MixedMechanics<dim>::assemble(const MechanicalBoundaryConditions<dim> &bc,
                                const NodalContribution<dim>            *contact,
                                double                                   t_n,
                                double                                   dt,
                                bool                                     with_matrix,
                                std::string                             &failure)
  {
    Timer              timer;
    // A prepared layout belongs to the next mesh: the matrix no longer fits
    // this one until setup() has run.
    AssertThrow(!layout_prepared, ExcMessage("MixedMechanics: prepare_layout() was not followed by setup()"));
    const unsigned int dpc = fe.n_dofs_per_cell();
    std::vector<types::global_dof_index> dofs(dpc);

    // The tangent goes straight into the CSR arrays of the Trilinos matrix
    // through positions found once per mesh (setup()): no search per entry.
    // Rows and columns of constrained DoFs get nothing but a diagonal 1
    // (the Δu there is prescribed; the diagonal scaling maps it to 1): the
    // cell worker zeroes them in its local matrix.
    int    *row_ptr = nullptr, *cols = nullptr;
    double *values  = nullptr;
    Epetra_CrsMatrix &A = const_cast<Epetra_CrsMatrix &>(matrix.trilinos_matrix());
    A.ExtractCrsDataPointers(row_ptr, cols, values);

    dealii::Vector<double> volume_scale(dof_handler.n_dofs());
    double                 total_volume   = 0;
    double                 external_norm2 = 0;
    const double           mu             = model.shear_modulus();

    // states() may have been replaced wholesale (a remesh undone).
    if (yield_memo.size() != committed.size())
      yield_memo.assign(committed.size(), StaticYieldMemo());
    // The geometry on x_n, once per step (CellGeometry).
    if (!cell_geometry_current)
      {
        cell_geometry.resize(cells.size());
        for (unsigned int c = 0; c < cells.size(); ++c)
          {
            CellGeometry &g = cell_geometry[c];
            g.det_jacobian  = p1_shape_gradients<dim>(cells[c], g.grad_X);
            for (unsigned int a = 0; a <= dim; ++a)
              g.vertices[a] = cells[c]->vertex_index(a);
          }
        cell_geometry_current = true;
      }

    // Cells in parallel (TBB): each writes its own slots of the per-cell
    // results; then every matrix entry and residual row sums its cells'
    // contributions in cell order (P1CsrLayout::gather_*), also in
    // parallel. The result is bit-identical for any number of threads, and
    // no serial scatter limits the speed-up (a WorkStream copier did).
    const Tensor<1, dim> body_force = bc.body_force;
    const unsigned int   n_cells    = cells.size();
    parallel::apply_to_subranges(
      0u, n_cells,
      [&](const unsigned int begin, const unsigned int end) {
        CellScratch scratch;
        for (unsigned int c = begin; c < end; ++c)
          assemble_cell(cells[c], scratch, dt, body_force, with_matrix);
      },
      /*grainsize=*/64);
    for (unsigned int c = 0; c < n_cells; ++c)
      {
        if (!cell_failures[c].empty())
          {
            failure = cell_failures[c];
            return 0;
          }
        total_volume += cell_volumes[c];
      }
    layout.gather_vector(cell_residuals.data(), internal_force.begin());
    layout.gather_vector(cell_volume_scales.data(), volume_scale.begin());
    if (with_matrix)
      {
        layout.gather_matrix(cell_matrices.data(), values);
        for (const auto &[dof, value] : prescribed)
          values[layout.diagonal(dof)] = 1.0;
      }

    // Neumann: dead traction on the configuration x_n (Eq. 4, F_ext).
    if (!bc.traction.empty())
      {
        std::vector<std::array<double, dim + 1>> N_face(face_quadrature.size());
        std::vector<double>                      JxW_face(face_quadrature.size());
        for (const auto &cell : dof_handler.active_cell_iterators())
          for (const unsigned int f : cell->face_indices())
            if (cell->face(f)->at_boundary() && bc.traction.count(cell->face(f)->boundary_id()))
              {
                const Tensor<1, dim> t =
                  bc.traction_factor(t_n + dt) * bc.traction.at(cell->face(f)->boundary_id());
                p1_face_values<dim>(cell, f, face_quadrature, N_face, JxW_face);
                cell->get_dof_indices(dofs);
                for (unsigned int q = 0; q < face_quadrature.size(); ++q)
                  for (unsigned int i = 0; i < dpc; ++i)
                    if (comp[i] < dim)
                      {
                        const double fi = N_face[q][node[i]] * t[comp[i]] * JxW_face[q];
                        internal_force(dofs[i]) -= fi;
                        external_norm2 += fi * fi;
                      }
              }
      }

    // Nodal contributions (penalty contact with the tool).
    total_contact_force = 0;
    double contact_norm2 = 0;
    if (contact)
      {
        const std::vector<Point<dim>> &x = tria->get_vertices();
        std::vector<Tensor<1, dim>>    du(x.size());
        for (unsigned int v = 0; v < x.size(); ++v)
          for (unsigned int d = 0; d < dim; ++d)
            du[v][d] = solution(vertex_to_dof[v][d]);
        NodalSystem<dim> system;
        system.add_force = [&](unsigned int v, const Tensor<1, dim> &f) {
          for (unsigned int d = 0; d < dim; ++d)
            internal_force(vertex_to_dof[v][d]) -= f[d];
          total_contact_force += f;
          contact_norm2 += f.norm_square();
        };
        system.add_stiffness = [&](unsigned int a, unsigned int b, const Tensor<2, dim> &k) {
          if (!with_matrix)
            return;
          AssertThrow(a == b, ExcMessage("nodal stiffness couples only a vertex with itself"));
          for (unsigned int d = 0; d < dim; ++d)
            for (unsigned int e = 0; e < dim; ++e)
              {
                const auto row = vertex_to_dof[a][d], col = vertex_to_dof[a][e];
                // The DoFs of a vertex are consecutive: (row, col) lies
                // e − d entries from row's diagonal.
                if (!constrained[row] && !constrained[col])
                  values[layout.diagonal(row) + e - d] += k[d][e];
              }
        };
        Timer contact_timer;
        contact->assemble(x, du, contact_measure, t_n, dt, system);
        contact_seconds += contact_timer.wall_time();
      }


    // The force scale: reactions (the residual at constrained dofs), external
    // and contact forces. The volume scale: |ln J| + |p|/κ.
    residual = internal_force;
    double reaction_norm2 = 0;
    for (const auto &[dof, value] : prescribed)
      {
        reaction_norm2 += residual(dof) * residual(dof);
        residual(dof) = 0;
      }
    double ru2 = 0, rp2 = 0, vs2 = 0;
    for (const auto &vd : vertex_to_dof)
      {
        for (unsigned int d = 0; d < dim; ++d)
          ru2 += residual(vd[d]) * residual(vd[d]);
        rp2 += residual(vd[dim]) * residual(vd[dim]);
        vs2 += volume_scale(vd[dim]) * volume_scale(vd[dim]);
      }
    const double force_scale = std::sqrt(reaction_norm2 + external_norm2 + contact_norm2);
    assembly_seconds += timer.wall_time();
    // A body at rest has zero residuals and zero scales: that is converged.
    // Floors: the force and volume change of a strain of 1e-6 (μ·1e-6 on the
    // boundary; 1e-6 of the volume), so that a body at rest, whose residual
    // is round-off, counts as converged.
    double boundary_total = 0;
    for (const double m : boundary_measure)
      boundary_total += m;
    const double force_floor  = 1e-6 * mu * boundary_total;
    const double volume_floor = 1e-6 * total_volume / std::sqrt(double(vertex_to_dof.size()));
    const double r_u = std::sqrt(ru2) / std::max(force_scale, force_floor);
    const double r_p = std::sqrt(rp2) / std::max(std::sqrt(vs2), volume_floor);
    last_residual_norms = {std::sqrt(ru2), std::sqrt(rp2), std::max(force_scale, force_floor),
                           std::max(std::sqrt(vs2), volume_floor)};
    if (!std::isfinite(r_u) || !std::isfinite(r_p))
      failure = "non-finite residual (r_u = " + std::to_string(r_u) + ", r_p = " + std::to_string(r_p) + ")";
    return std::max(r_u, r_p);
  }

  template <int dim>
  void
  MixedMechanics<dim>::solve_linear(dealii::Vector<double> &du)
  {
    Timer                        timer;
    const IndexSet               all = complete_index_set(dof_handler.n_dofs());
    TrilinosWrappers::MPI::Vector x(all, MPI_COMM_SELF), b(all, MPI_COMM_SELF);
    b = residual;
    b *= -1.0;

    // Symmetric diagonal scaling D^{-1/2} K D^{-1/2}: the u rows scale like
    // μ h^{dim-2}, the p rows like h^dim/κ, some 25 orders of magnitude apart,
    // which costs a direct solver digits and Newton its quadratic rate.
    Epetra_CrsMatrix &A = const_cast<Epetra_CrsMatrix &>(matrix.trilinos_matrix());
    Epetra_Vector     scaling(A.RowMap());
    A.ExtractDiagonalCopy(scaling);
    for (int i = 0; i < scaling.MyLength(); ++i)
      scaling[i] = scaling[i] != 0.0 ? 1.0 / std::sqrt(std::abs(scaling[i])) : 1.0;
    A.LeftScale(scaling);
    A.RightScale(scaling);
    Epetra_Vector &bv = *b.trilinos_vector()(0);
    bv.Multiply(1.0, scaling, bv, 0.0);

    if (parameters.linear_solver == "umfpack")
      {
        Epetra_Vector &b_vector = *b.trilinos_vector()(0);
        Epetra_Vector &x_vector = *x.trilinos_vector()(0);
        umfpack.solve(A, &b_vector[0], &x_vector[0], "mechanics");
      }
    else if (parameters.linear_solver == "direct")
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
  }

  template <int dim>
  NewtonReport
  MixedMechanics<dim>::solve_step(double t_n, double dt, const MechanicalBoundaryConditions<dim> &bc,
                                  const NodalContribution<dim> *contact)
  {
    NewtonReport report;
    make_constraints(dt, bc);

    // Initial guess: the last increment scaled to this Δt, pressure as is,
    // then the prescribed values.
    const double scale = (parameters.extrapolate_initial_guess && previous_dt > 0) ? dt / previous_dt : 0.0;
    for (unsigned int v = 0; v < vertex_to_dof.size(); ++v)
      {
        for (unsigned int d = 0; d < dim; ++d)
          solution(vertex_to_dof[v][d]) = scale * vertex_du[v][d];
        solution(vertex_to_dof[v][dim]) = vertex_p[v];
      }
    for (const auto &[dof, value] : prescribed)
      solution(dof) = value;

    dealii::Vector<double> du(solution.size());
    double                 increment_ratio = 1;
    // Backtracking line search: a step that raises the residual, or inverts
    // an element, is halved (up to max_backtracks times) before the next
    // Newton iteration; the assembly at the trial point serves both.
    // The merit function of the line search uses the scales of the step's
    // first iterate, frozen: the relative residual's own scale contains the
    // contact forces of the iterate, which change by orders of magnitude
    // when nodes enter or leave contact.
    const unsigned int max_backtracks = 8;
    double             step_length = 1, merit_base = 0, r_base = 0;
    std::array<double, 2> frozen_scale{};
    auto merit = [&]() {
      return std::hypot(last_residual_norms[0] / frozen_scale[0], last_residual_norms[1] / frozen_scale[1]);
    };
    unsigned int       backtracks = 0;
    // The tangent is formed with the residual, except where the iterate is
    // expected to be the converged one: the last correction was below the
    // increment tolerance and the residual before it below √tol, so that
    // the quadratic rate puts the new residual at about tol. If the
    // prediction fails, the same iterate is assembled again with the
    // tangent. This saves the tangent of the last assembly of most steps.
    bool with_matrix = true;
    for (unsigned int it = 0; it <= parameters.max_iterations;)
      {
        std::string  failure;
        const double r = assemble(bc, contact, t_n, dt, with_matrix, failure);
        if (it == 0 && failure.empty())
          frozen_scale = {last_residual_norms[2], last_residual_norms[3]};
        // Near the tolerance the residual is at round-off level and may
        // rise a little: that is no reason to backtrack.
        // A step is rejected only if both measures got worse: the frozen
        // merit (robust when contact forces jump) and the relative residual.
        const bool worse = it > 0 && (!failure.empty() || (merit() > merit_base && r > r_base &&
                                                          r > 10 * parameters.residual_tolerance));
        if (worse && backtracks < max_backtracks)
          {
            step_length *= 0.5;
            solution.add(-step_length, du);
            ++backtracks;
            ++report.line_search_cuts;
            with_matrix = true;
            continue;
          }
        if (!failure.empty())
          {
            report.failure = "Newton iteration " + std::to_string(it) + ": " + failure;
            return report;
          }
        report.residuals.push_back(r);
        if (it > 0 && r < parameters.residual_tolerance && increment_ratio * step_length < parameters.increment_tolerance)
          {
            report.converged  = true;
            report.iterations = it;
            last_dt           = dt;
            return report;
          }
        if (!with_matrix)
          {
            // Not converged after all: this iterate again, with the tangent.
            report.residuals.pop_back();
            with_matrix = true;
            ++report.extra_assemblies;
            continue;
          }
        if (it == parameters.max_iterations)
          break;
        if (it > 2 && r > 1e4 * report.residuals.front())
          {
            report.failure = "Newton diverged at iteration " + std::to_string(it) +
                             " (relative residual " + std::to_string(r) + ")";
            return report;
          }
        solve_linear(du);
        solution += du;
        step_length = 1;
        backtracks  = 0;
        merit_base  = merit();
        r_base      = r;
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
        increment_ratio       = std::sqrt(du2 / std::max(u2, u_floor2));
        with_matrix = !(increment_ratio < parameters.increment_tolerance && r < std::sqrt(parameters.residual_tolerance));
        report.iterations = ++it;
      }
    // Where: the vertex carrying the largest out-of-balance force.
    double worst = -1;
    for (unsigned int v = 0; v < vertex_to_dof.size(); ++v)
      {
        if (!tria->vertex_used(v))
          continue; // no DoFs: vertex_to_dof holds zeros there
        double r2 = 0;
        for (unsigned int d = 0; d < dim; ++d)
          r2 += residual(vertex_to_dof[v][d]) * residual(vertex_to_dof[v][d]);
        if (r2 > worst)
          {
            worst               = r2;
            report.worst_vertex = v;
          }
      }
    std::ostringstream s;
    s << "Newton did not converge in " << parameters.max_iterations << " iterations (relative residual "
      << report.residuals.back() << ", tolerance " << parameters.residual_tolerance << ")";
    if (report.worst_vertex >= 0)
      {
        const unsigned int v = report.worst_vertex;
        Point<dim> x = tria->get_vertices()[v];
        for (unsigned int d = 0; d < dim; ++d)
          {
            x[d] += solution(vertex_to_dof[v][d]);
            report.worst_position[d] = x[d];
          }
        report.worst_on_boundary = boundary_measure[v] > 0;
        s << "; largest residual " << std::sqrt(worst) / std::max(last_residual_norms[2], 1e-300)
          << " of the force scale at node " << v << " (x = " << x << ", "
          << (report.worst_on_boundary ? "boundary" : "interior") << ")";
      }
    report.failure = s.str();
    return report;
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

  template <int dim>
  void
  MixedMechanics<dim>::commit()
  {
    committed.swap(trial);
    trial       = committed;
    previous_dt = last_dt;
    for (unsigned int v = 0; v < vertex_to_dof.size(); ++v)
      {
        for (unsigned int d = 0; d < dim; ++d)
          vertex_du[v][d] = solution(vertex_to_dof[v][d]);
        vertex_p[v] = solution(vertex_to_dof[v][dim]);
      }
    cell_geometry_current = false; // the mesh moves to x_{n+1}
    std::vector<bool> moved(tria->n_vertices(), false);
    for (const auto &cell : tria->active_cell_iterators())
      for (const unsigned int v : cell->vertex_indices())
        if (!moved[cell->vertex_index(v)])
          {
            moved[cell->vertex_index(v)] = true;
            cell->vertex(v) += vertex_du[cell->vertex_index(v)];
          }
  }

  template <int dim>
  Tensor<1, dim>
  MixedMechanics<dim>::reaction(unsigned int boundary_id) const
  {
    Tensor<1, dim> r;
    if (boundary_id < boundary_vertices_by_id.size())
      for (const unsigned int v : boundary_vertices_by_id[boundary_id])
        for (unsigned int d = 0; d < dim; ++d)
          r[d] += internal_force(vertex_to_dof[v][d]);
    return r;
  }

  template class MixedMechanics<2>;
  template class MixedMechanics<3>;
} // namespace pfem_cut
