#include <pfem_cut/base/input_error.h>
#include <pfem_cut/base/mpi_ranks.h>
#include <pfem_cut/geometry/simplex_mesh.h>
#include <pfem_cut/geometry/simplex_quadrature.h>
#include <pfem_cut/mechanics/mixed_mechanics.h>

#include <deal.II/base/timer.h>
#include <deal.II/fe/fe_simplex_p.h>

#include <Epetra_CrsMatrix.h>

#include <algorithm>
#include <cmath>

namespace pfem_cut
{
  void
  SolverParameters::declare_parameters(ParameterHandler &prm)
  {
    prm.enter_subsection("Solver");
    prm.declare_entry("Max Newton iterations", "25", Patterns::Integer(1),
                      "Newton-Raphson iterations before the step counts as failed.");
    prm.declare_entry("Residual tolerance", "1e-5", Patterns::Double(0),
                      "Relative residual: |R_u| / force scale and |R_p| / volume-change scale.");
    prm.declare_entry("Increment tolerance", "1e-4", Patterns::Double(0),
                      "Relative Newton correction |δu| / |Δu|.");
    prm.declare_entry("Linear solver", "auto", Patterns::Selection("auto|umfpack|direct|gmres|amg"),
                      "'auto': 'umfpack' in 2D; in 3D 'umfpack' up to 4,000 particles and 'amg' above, "
                      "chosen anew at every remesh (the measured crossover of whole cuts, "
                      "doc/linear_solvers.md). 'umfpack': UMFPACK on the Trilinos matrix's CSR arrays (no copy), symbolic "
                      "factorization reused while the mesh stays; the fastest for 2D. 'direct': "
                      "Trilinos Amesos with MUMPS. 'gmres': Trilinos GMRES with ILU(1). 'amg': GMRES with a "
                      "block-triangular preconditioner, one AMG V-cycle (Trilinos ML, rigid-body modes) on "
                      "the displacement block and one on the diagonal Schur complement of the pressure "
                      "(PPP and bulk modulus included), solved to a relative residual of 0.1 times the "
                      "Newton residual; a solve that needs more than 'Iterative max iterations' is done "
                      "by UMFPACK instead (doc/linear_solvers.md). On several MPI ranks only 'amg' is "
                      "distributed, and 'auto' picks it (doc/parallel.md).");
    prm.declare_entry("Iterative tolerance", "1e-10", Patterns::Double(0),
                      "Relative tolerance of the GMRES solve.");
    prm.declare_entry("Iterative max iterations", "200", Patterns::Integer(1),
                      "'amg': GMRES iterations of one linear solve before it is done by UMFPACK instead.");
    prm.declare_entry("Factorization reuse iterations", "10", Patterns::Integer(0),
                      "'umfpack': at most this many GMRES iterations, preconditioned with the LU "
                      "factors of an earlier Newton iteration on the same mesh, before the tangent is "
                      "factorized anew; GMRES solves to a relative residual of 0.1 times the Newton "
                      "residual (inexact Newton). 0: a new factorization at every Newton iteration.");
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
    reuse_iterations          = prm.get_integer("Factorization reuse iterations");
    iterative_max_iterations  = prm.get_integer("Iterative max iterations");
    ppp_alpha                 = prm.get_double("PPP alpha");
    extrapolate_initial_guess = prm.get_bool("Extrapolate initial guess");
    threads                   = prm.get_integer("Threads");
    prm.leave_subsection();
    require_input(residual_tolerance > 0, "Solver/Residual tolerance", "must be > 0");
    require_input(increment_tolerance > 0, "Solver/Increment tolerance", "must be > 0");
    require_input(n_ranks() == 1 || linear_solver == "auto" || linear_solver == "amg", "Solver/Linear solver",
                  "'" + linear_solver + "' solves on one MPI rank; on " + std::to_string(n_ranks()) +
                    " ranks use 'amg' or 'auto'");
  }

  std::string
  effective_linear_solver(const std::string &choice, unsigned int dim, std::size_t n_vertices,
                          unsigned int n_ranks)
  {
    if (choice != "auto")
      return choice;
    // On several ranks only amg is distributed (SolverParameters refuses
    // the others there).
    if (n_ranks > 1)
      return "amg";
    // From whole cuts (doc/linear_solvers.md, "What auto picks"): in the
    // one whole 2D cut measured (1.1e4 particles) amg took twice the
    // linear-solve time of UMFPACK with its LU reuse, so 2D stays with
    // UMFPACK; in 3D amg (for a fifth of the solves) made the refined
    // cut3d 11% slower at 1.7e3 particles and was 2.9x faster at 1e4, and
    // the switch lies between, at 4,000.
    if (dim == 2)
      return "umfpack";
    const std::size_t threshold = 4000;
    return n_vertices > threshold ? "amg" : "umfpack";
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
    // w_q·|det J_K|. Computing them directly is 20–35× cheaper than
    // FEValues with MappingFE, which is generic in the mapping
    // (doc/performance_kernels.md).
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

    collect_boundary_vertices();
    update_contact_measure();

    length_scale = std::pow(triangulation_measure(t) / t.n_active_cells(), 1.0 / dim);

    umfpack.reset();
    block_solver.reset();
    partition.build(t, run_communicator());
    linear_solver = effective_linear_solver(parameters.linear_solver, dim, t.n_used_vertices(), partition.n_ranks());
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
    if (partition.distributed())
      {
        std::vector<char> mine(t.n_active_cells(), 0);
        for (const unsigned int c : partition.my_cells())
          mine[c] = 1;
        layout.restrict_gathers_to_cells(mine);
      }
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
    block_layout_current  = false;
    committed.assign(t.n_active_cells() * quadrature.size(), MaterialState());
    trial = committed;
    yield_memo.assign(committed.size(), StaticYieldMemo());
    vertex_du.assign(n_vertices, Tensor<1, dim>());
    vertex_p.assign(n_vertices, 0.0);
  }

  template <int dim>
  void
  MixedMechanics<dim>::collect_boundary_vertices()
  {
    const unsigned int n_vertices = tria->n_vertices();
    boundary_measure.assign(n_vertices, 0.0);
    boundary_vertices_by_id.assign(256, {});
    std::vector<std::vector<bool>> seen(256);
    const auto on_boundary = [&](unsigned int id, unsigned int vi) {
      if (seen[id].empty())
        seen[id].assign(n_vertices, false);
      if (!seen[id][vi])
        {
          seen[id][vi] = true;
          boundary_vertices_by_id[id].push_back(vi);
        }
    };
    for (const auto &cell : tria->active_cell_iterators())
      for (const unsigned int f : cell->face_indices())
        if (cell->face(f)->at_boundary())
          {
            const auto   face = cell->face(f);
            const double m    = face->measure();
            for (const unsigned int v : face->vertex_indices())
              {
                const unsigned int vi = face->vertex_index(v);
                boundary_measure[vi] += m / face->n_vertices();
                on_boundary(face->boundary_id(), vi);
              }
          }
    if (vertex_tags.empty())
      return;
    AssertThrow(vertex_tags.size() == n_vertices,
                ExcMessage("MixedMechanics: " + std::to_string(vertex_tags.size()) + " vertex tags for " +
                           std::to_string(n_vertices) + " vertices"));
    for (unsigned int vi = 0; vi < n_vertices; ++vi)
      for (std::uint64_t bits = vertex_tags[vi]; bits != 0; bits &= bits - 1)
        on_boundary(__builtin_ctzll(bits), vi);
  }

  template <int dim>
  void
  MixedMechanics<dim>::set_vertex_couplings(const std::vector<std::array<unsigned int, 2>> &pairs)
  {
    layout.set_vertex_couplings(pairs);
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
  double
  MixedMechanics<dim>::assemble(const MechanicalBoundaryConditions<dim> &bc,
                                const NodalContribution<dim>            *contact,
                                double                                   t_n,
                                double                                   dt,
                                bool                                     with_matrix,
                                std::string                             &failure)
  {
    Timer timer;
    // A prepared layout belongs to the next mesh: the matrix no longer fits
    // this one until setup() has run.
    AssertThrow(!layout_prepared, ExcMessage("MixedMechanics: prepare_layout() was not followed by setup()"));
    // states() may have been replaced wholesale (a remesh undone).
    if (yield_memo.size() != committed.size())
      yield_memo.assign(committed.size(), StaticYieldMemo());
    if (!cell_geometry_current)
      update_cell_geometry();

    failure = first_message_across_ranks(assemble_cells(dt, bc.body_force, with_matrix), run_communicator());
    if (!failure.empty())
      return 0;
    double total_volume = 0;
    for (const double v : cell_volumes)
      total_volume += v;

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
    layout.gather_vector(cell_residuals.data(), internal_force.begin());
    layout.gather_vector(cell_volume_scales.data(), volume_scale.begin());
    if (with_matrix)
      layout.gather_matrix(cell_matrices.data(), values);
    if (partition.distributed())
      sum_over_ranks(volume_scale, with_matrix ? values : nullptr, total_volume);
    if (with_matrix)
      for (const auto &[dof, value] : prescribed)
        values[layout.diagonal(dof)] = 1.0;

    const double external_norm2 = bc.traction.empty() ? 0.0 : add_tractions(bc, t_n, dt);
    total_contact_force         = 0;
    const double contact_norm2  = contact ? add_nodal_contribution(*contact, t_n, dt, with_matrix, values) : 0.0;
    const double r = relative_residual(external_norm2, contact_norm2, total_volume, volume_scale, failure);
    assembly_seconds += timer.wall_time();
    return r;
  }

  template <int dim>
  void
  MixedMechanics<dim>::sum_over_ranks(dealii::Vector<double> &volume_scale, double *values, double &total_volume)
  {
    // Each rank gathered its own cells (the others' slots hold zeros).
    const MPI_Comm comm = partition.communicator();
    pfem_cut::sum_over_ranks(internal_force.begin(), internal_force.size(), comm);
    pfem_cut::sum_over_ranks(volume_scale.begin(), volume_scale.size(), comm);
    pfem_cut::sum_over_ranks(&total_volume, 1, comm);
    if (values)
      pfem_cut::sum_over_ranks(values, layout.n_nonzeros(), comm);
  }

  template <int dim>
  void
  MixedMechanics<dim>::update_cell_geometry()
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

  template <int dim>
  double
  MixedMechanics<dim>::add_tractions(const MechanicalBoundaryConditions<dim> &bc, double t_n, double dt)
  {
    // Dead traction on the configuration x_n (Eq. 4, F_ext).
    const unsigned int                       dpc = fe.n_dofs_per_cell();
    std::vector<types::global_dof_index>     dofs(dpc);
    std::vector<std::array<double, dim + 1>> N_face(face_quadrature.size());
    std::vector<double>                      JxW_face(face_quadrature.size());
    double                                   external_norm2 = 0;
    for (const auto &cell : dof_handler.active_cell_iterators())
      for (const unsigned int f : cell->face_indices())
        if (cell->face(f)->at_boundary() && bc.traction.count(cell->face(f)->boundary_id()))
          {
            const Tensor<1, dim> t = bc.traction_factor(t_n + dt) * bc.traction.at(cell->face(f)->boundary_id());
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
    return external_norm2;
  }

  template <int dim>
  double
  MixedMechanics<dim>::add_nodal_contribution(const NodalContribution<dim> &contact, double t_n, double dt,
                                              bool with_matrix, double *values)
  {
    const std::vector<Point<dim>> &x = tria->get_vertices();
    std::vector<Tensor<1, dim>>    du(x.size());
    for (unsigned int v = 0; v < x.size(); ++v)
      for (unsigned int d = 0; d < dim; ++d)
        du[v][d] = solution(vertex_to_dof[v][d]);
    double           contact_norm2 = 0;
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
      for (unsigned int d = 0; d < dim; ++d)
        for (unsigned int e = 0; e < dim; ++e)
          {
            const auto row = vertex_to_dof[a][d], col = vertex_to_dof[b][e];
            if (constrained[row] || constrained[col])
              continue;
            // The DoFs of a vertex are consecutive: (row, col) of one vertex
            // lies e − d entries from row's diagonal. Two vertices couple
            // where the layout has their entries (set_vertex_couplings);
            // elsewhere that block stays out of the tangent.
            const unsigned int k_pos = a == b ? layout.diagonal(row) + e - d : layout.position(row, col);
            if (k_pos != numbers::invalid_unsigned_int)
              values[k_pos] += k[d][e];
          }
    };
    Timer contact_timer;
    contact.assemble(x, du, contact_measure, t_n, dt, system);
    contact_seconds += contact_timer.wall_time();
    return contact_norm2;
  }

  template <int dim>
  double
  MixedMechanics<dim>::relative_residual(double external_norm2, double contact_norm2, double total_volume,
                                         const dealii::Vector<double> &volume_scale, std::string &failure)
  {
    // The force scale: reactions (the residual at constrained dofs), external
    // and contact forces. The volume scale: |ln J| + |p|/κ.
    residual              = internal_force;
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
    // A body at rest has zero residuals and zero scales: that is converged.
    // Floors: the force and volume change of a strain of 1e-6 (μ·1e-6 on the
    // boundary; 1e-6 of the volume), so that a body at rest, whose residual
    // is round-off, counts as converged.
    double boundary_total = 0;
    for (const double m : boundary_measure)
      boundary_total += m;
    const double force_floor  = 1e-6 * model.shear_modulus() * boundary_total;
    const double volume_floor = 1e-6 * total_volume / std::sqrt(double(vertex_to_dof.size()));
    const double r_u          = std::sqrt(ru2) / std::max(force_scale, force_floor);
    const double r_p          = std::sqrt(rp2) / std::max(std::sqrt(vs2), volume_floor);
    last_residual_norms       = {{std::sqrt(ru2), std::sqrt(rp2), std::max(force_scale, force_floor),
                                  std::max(std::sqrt(vs2), volume_floor)}};
    if (!std::isfinite(r_u) || !std::isfinite(r_p))
      failure = "non-finite residual (r_u = " + std::to_string(r_u) + ", r_p = " + std::to_string(r_p) + ")";
    return std::max(r_u, r_p);
  }

  template <int dim>
  void
  MixedMechanics<dim>::commit()
  {
    // Every rank updated the material points of its own cells.
    partition.share_cell_data(trial, quadrature.size());
    partition.share_cell_data(yield_memo, quadrature.size());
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
    block_layout_current  = false;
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
