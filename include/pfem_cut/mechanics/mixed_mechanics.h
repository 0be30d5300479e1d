#pragma once

#include <deal.II/base/parameter_handler.h>
#include <deal.II/base/quadrature_lib.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/fe/fe_system.h>
#include <deal.II/fe/mapping_fe.h>
#include <deal.II/grid/tria.h>
#include <deal.II/lac/affine_constraints.h>
#include <deal.II/lac/trilinos_sparse_matrix.h>
#include <deal.II/lac/vector.h>

#include <pfem_cut/base/newton_report.h>
#include <pfem_cut/constitutive/constitutive_model.h>
#include <pfem_cut/linear_algebra/block_saddle_point_solver.h>
#include <pfem_cut/linear_algebra/lu_reuse_solver.h>
#include <pfem_cut/linear_algebra/p1_csr_layout.h>
#include <pfem_cut/mechanics/boundary_conditions.h>
#include <pfem_cut/mechanics/cell_partition.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace pfem_cut
{
  /// Newton–Raphson and linear-solver settings ("subsection Solver").
  struct SolverParameters
  {
    unsigned int max_iterations  = 25;
    double       residual_tolerance  = 1e-5;
    double       increment_tolerance = 1e-4;
    std::string  linear_solver   = "auto";
    double       iterative_tolerance = 1e-10;
    /// 'amg': GMRES iterations before a solve falls back to a factorization.
    unsigned int iterative_max_iterations = 200;
    /// 'umfpack': GMRES iterations on the last LU factors of the mesh
    /// before a new factorization (0: factorize at every Newton iteration).
    unsigned int reuse_iterations = 10;
    /// α of the PPP term (α/μ)∫(N−Ñ)(N−Ñ)ᵀ (Eq. 4); 0 switches PPP off.
    double       ppp_alpha = 1.0;
    bool         extrapolate_initial_guess = true;
    /// Threads of the cell assembly (0: all cores, or DEAL_II_NUM_THREADS).
    unsigned int threads = 0;

    static void declare_parameters(ParameterHandler &prm);
    void        parse_parameters(ParameterHandler &prm);
  };

  /**
   * The linear solver that `choice` means on a mesh of `n_vertices`
   * particles in `dim` dimensions: `choice` itself, or for 'auto' the
   * faster of 'umfpack' and 'amg' in the whole cuts measured in
   * doc/linear_solvers.md ('umfpack' in 2D and below the 3D crossover).
   */
  std::string effective_linear_solver(const std::string &choice, unsigned int dim, std::size_t n_vertices,
                                      unsigned int n_ranks = 1);

  /// Per-vertex forces and stiffness added by a nodal contribution (contact).
  template <int dim>
  struct NodalSystem
  {
    /// Force acting on vertex v (enters the residual as −f).
    std::function<void(unsigned int v, const Tensor<1, dim> &f)> add_force;
    /// −∂f_a/∂x_b, added to the tangent.
    std::function<void(unsigned int a, unsigned int b, const Tensor<2, dim> &k)> add_stiffness;
  };

  /**
   * Something that puts forces on vertices: penalty contact with the tool.
   * Called once per Newton iteration with the converged positions x_n, the
   * trial increments Δu (x_{n+1} = x_n + Δu), the boundary measure of each
   * vertex (0 for interior vertices), the time t_n and the step Δt.
   */
  template <int dim>
  class NodalContribution
  {
  public:
    virtual ~NodalContribution() = default;
    virtual void assemble(const std::vector<Point<dim>>     &x_n,
                          const std::vector<Tensor<1, dim>> &du,
                          const std::vector<double>         &boundary_measure,
                          double                             t_n,
                          double                             dt,
                          NodalSystem<dim>                  &system) const = 0;
  };


  /**
   * The mixed displacement–pressure problem of Eqs. 3–4 on a simplex mesh,
   * updated Lagrangian and quasi-static: P1 displacement increment Δu and
   * P1 Kirchhoff pressure p, with PPP stabilization (Section 2.2).
   *
   * The mesh is the converged configuration x_n. Residuals are integrated on
   * it and pulled back with f = 1 + ∇_{x_n}Δu:
   *   R_u = ∫ ∇_{x_{n+1}}N · τ dV_0 − F_ext,
   *   R_p = ∫ N (ln J − p/κ) dV_0 − (α/μ) ∫_e (N−Ñ)(p−p̃) dV_0,
   * with dV_0 = dV_n / J_n. R_p is Eq. 4's pressure equation times −1, which
   * makes the tangent symmetric (doc/theory.md).
   */
  template <int dim>
  class MixedMechanics
  {
  public:
    static constexpr unsigned int n_components = dim + 1;

    MixedMechanics(const ConstitutiveModel &model, const SolverParameters &parameters);
    ~MixedMechanics();
    MixedMechanics(const MixedMechanics &) = delete;
    MixedMechanics &operator=(const MixedMechanics &) = delete;

    /// Distributes DoFs on `tria` (the caller owns it and keeps it alive).
    /// Material states are reset to the virgin state.
    void setup(Triangulation<dim> &tria);

    /**
     * Optional, before setup() and before `tria` is built: the CSR layout
     * and matrix predicted from the cells' vertex lists in active-cell order
     * (triangulation_cell_vertices()). It touches nothing but the layout and
     * the matrix, so it may run on another core while deal.II builds the
     * triangulation. setup() uses it if it matches the DoFs, else builds
     * them again (counted in layout_predictions_failed).
     */
    void prepare_layout(unsigned int n_vertices, const std::vector<unsigned int> &cell_vertices);
    /// Vertex pairs that a NodalContribution couples although they share no
    /// cell (self-contact), for the next prepare_layout() or setup(): the
    /// matrix gets their blocks, so that add_stiffness(a, b) lands.
    void set_vertex_couplings(const std::vector<std::array<unsigned int, 2>> &pairs);
    /**
     * Optional, before setup(): the boundary tags of the vertices (bit i:
     * the particle lies on the initial boundary i, ParticleCloud). A tagged
     * vertex then belongs to boundary i for the boundary conditions and the
     * reactions whether or not one of its faces has id i. A Dirichlet
     * condition holds the material it was put on: the α-shape can take away
     * every face of a plane at a particle (the side of a chip in the 3D
     * slice, where a removed tetrahedron leaves only faces through interior
     * particles), and the particle would then leave the plane u_z = 0. An
     * empty list (the default): the faces' ids alone.
     */
    void set_vertex_tags(std::vector<std::uint64_t> tags) { vertex_tags = std::move(tags); }
    unsigned int layout_predictions_used = 0, layout_predictions_failed = 0;
    /// The linear solver of the current mesh ('auto' resolved by setup()).
    const std::string &current_linear_solver() const { return linear_solver; }
    /// Factorizations and reuses of the 'umfpack' linear solve.
    const LuReuseSolver::Statistics &linear_solve_statistics() const { return umfpack.statistics(); }
    /// For a restart from a checkpoint.
    void set_linear_solve_statistics(const LuReuseSolver::Statistics &s) { umfpack.set_statistics(s); }
    /// The 'amg' solves, and how many of them fell back to a factorization.
    const BlockSaddlePointSolver::Statistics &block_solve_statistics() const { return block_solver.statistics(); }
    unsigned int                              block_solve_fallbacks() const { return block_solver_fallbacks; }

    const ConstitutiveModel &constitutive_model() const { return model; }
    /// Which rank integrates each cell of the current mesh (rebuilt by setup()).
    const CellPartition &cell_partition() const { return partition; }

    /// Number of material (quadrature) points per cell: where the
    /// constitutive update runs and the history lives.
    unsigned int n_q_points() const { return quadrature.size(); }
    const Quadrature<dim> &get_quadrature() const { return quadrature; }
    const MappingFE<dim>  &get_mapping() const { return mapping; }
    const DoFHandler<dim> &get_dof_handler() const { return dof_handler; }
    /// The u–p tangent of the last assembly (unscaled), for inspection and benchmarks.
    const TrilinosWrappers::SparseMatrix &system_matrix() const { return matrix; }
    std::size_t n_dofs() const { return dof_handler.n_dofs(); }

    /// Committed states, index cell->active_cell_index() * n_q_points() + q.
    std::vector<MaterialState> &states() { return committed; }
    const std::vector<MaterialState> &states() const { return committed; }

    /// Vertex temperatures (empty: every point at `uniform_temperature`).
    void set_temperature(const std::vector<double> *vertex_temperature, double uniform_temperature);

    /// Whether solve_step() records every assembled iterate in
    /// NewtonReport::trace (Output/Write Newton trace): one pass over the
    /// vertices per assembly, for the largest nodal residual.
    void record_iterations(bool on) { iteration_trace = on; }

    /// Newton–Raphson for one step of length dt at time t → t + dt.
    /// On success the trial state is kept for commit(); on failure nothing
    /// changes.
    NewtonReport solve_step(double t_n, double dt, const MechanicalBoundaryConditions<dim> &bc,
                            const NodalContribution<dim> *contact = nullptr);

    /**
     * Verifies the assembled tangent: relative difference between K·v and the
     * central difference (R(x+εv) − R(x−εv))/2ε along a pseudo-random
     * direction v, at the current iterate (e.g. after a solve_step() with a
     * small iteration limit). For tests; changes only the trial state.
     */
    double tangent_check(double t_n, double dt, const MechanicalBoundaryConditions<dim> &bc,
                         const NodalContribution<dim> *contact, double eps);

    /// Commits the converged step: states, pressure, and moves the mesh.
    void commit();

    /// After a remesh: the last step's increment (for the extrapolated
    /// initial guess) and the pressure, per vertex of the new mesh.
    void set_vertex_fields(const std::vector<Tensor<1, dim>> &increment, const std::vector<double> &pressure)
    {
      vertex_du = increment;
      vertex_p  = pressure;
    }

    /// Δt of the last converged step, which scales the extrapolated initial
    /// guess of the next one; it outlives setup() (a checkpoint stores it).
    double previous_step_length() const { return previous_dt; }
    void   restore_previous_step_length(double dt) { previous_dt = last_dt = dt; }
    /// The yield memos of the material points (StaticYieldMemo): between
    /// the remeshes they carry the last plastic multiplier, where the next
    /// return mapping starts, so a checkpoint stores them too.
    std::vector<StaticYieldMemo>       &yield_memos() { return yield_memo; }
    const std::vector<StaticYieldMemo> &yield_memos() const { return yield_memo; }

    /// Vertex values (index = triangulation vertex index).
    const std::vector<Tensor<1, dim>> &vertex_increment() const { return vertex_du; }
    std::vector<double>                &vertex_pressure() { return vertex_p; }
    const std::vector<double>          &vertex_pressure() const { return vertex_p; }

    /// Reaction force on boundary id b after the last converged solve.
    Tensor<1, dim> reaction(unsigned int boundary_id) const;
    /// Total force of the nodal contribution (contact) on the body.
    const Tensor<1, dim> &contact_force() const { return total_contact_force; }

    /// Vertex→DoF table: dof of component c at vertex v.
    const std::vector<std::array<types::global_dof_index, n_components>> &vertex_dofs() const
    {
      return vertex_to_dof;
    }
    /// Boundary measure (length/area) associated with each vertex.
    const std::vector<double> &vertex_boundary_measure() const { return boundary_measure; }
    /// Interior vertices get this contact measure (0: none, the default):
    /// the nodal contribution then also acts on interior vertices.
    void set_interior_contact_measure(double m);
    /// h^(dim−1), h the mean cell size of the current mesh.
    double mean_face_measure() const { return std::pow(length_scale, dim - 1); }

    /// Wall time of the last solve's phases (assembly, linear solve) [s].
    double assembly_seconds = 0, solve_seconds = 0;
    /// Of assembly_seconds: contact detection and forces [s].
    double contact_seconds = 0;

  private:
    struct CellGeometry;
    /// Per-thread buffers of the cell assembly (mixed_cell_assembly.cc).
    struct CellScratch;

    /// On several ranks: the sums over the ranks' cells of the residual,
    /// the volume scales, the tangent (`values`, if not null) and the
    /// volume, on every rank.
    void sum_over_ranks(dealii::Vector<double> &volume_scale, double *values, double &total_volume);

    void make_constraints(double dt, const MechanicalBoundaryConditions<dim> &bc);
    /// boundary_vertices_by_id and boundary_measure of the current mesh.
    void collect_boundary_vertices();

    // ---- the global assembly (mixed_mechanics.cc)
    /// Assembles residual (and the tangent if `with_matrix`); returns the
    /// relative residual max(r_u, r_p) used for convergence.
    double assemble(const MechanicalBoundaryConditions<dim> &bc, const NodalContribution<dim> *contact,
                    double t_n, double dt, bool with_matrix, std::string &failure);
    /// ∇_X N, det J_K and the vertices of every cell on x_n (CellGeometry).
    void update_cell_geometry();
    /// Eq. 4's F_ext on Γ_N: the dead tractions, into internal_force;
    /// returns their squared norm.
    double add_tractions(const MechanicalBoundaryConditions<dim> &bc, double t_n, double dt);
    /// The nodal contribution (contact) into internal_force and the CSR
    /// values; returns the squared norm of its forces.
    double add_nodal_contribution(const NodalContribution<dim> &contact, double t_n, double dt,
                                  bool with_matrix, double *values);
    /// residual = internal_force without the reactions; the relative
    /// residuals r_u, r_p from the force and volume scales.
    double relative_residual(double external_norm2, double contact_norm2, double total_volume,
                             const dealii::Vector<double> &volume_scale, std::string &failure);

    // ---- the cell assembly (mixed_cell_assembly.cc)
    /// Every cell, in parallel, into the per-cell slots; returns the first
    /// cell failure (empty: none).
    std::string assemble_cells(double dt, const Tensor<1, dim> &body_force, bool with_matrix);
    /// One cell's contribution into its slots of the per-cell results.
    void assemble_cell(const typename DoFHandler<dim>::active_cell_iterator &cell,
                       CellScratch                                         &scratch,
                       double                                               dt,
                       const Tensor<1, dim>                                &body_force,
                       bool                                                 with_matrix);
    /// f = 1 + ∇_{x_n}Δu of the cell at the iterate `solution`.
    Tensor<2, dim> deformation_increment(const CellGeometry &geometry) const;
    /// The first cell that the iterate `solution` inverts (det f ≤ 0 or
    /// NaN, the test of cell_kinematics), or −1: an assembly there would
    /// fail.
    int first_inverted_cell();
    /// f = 1 + ∇_{x_n}Δu, det f, ∇_{x_{n+1}}N and the strain increment;
    /// false (and a message) if the cell is inverted.
    bool cell_kinematics(const typename DoFHandler<dim>::active_cell_iterator &cell,
                         CellScratch &scratch, bool with_matrix, std::string &failure) const;
    /// The constitutive update at every material point and the weighted
    /// sums of the cell (Σ w τ, Σ w c, Σ N w, ∫N_a N_b dV_0), with the
    /// ln J part of the pressure rows; false (and a message) on failure.
    bool integrate_material_points(const typename DoFHandler<dim>::active_cell_iterator &cell,
                                   CellScratch &scratch, bool with_matrix, double *cell_rhs,
                                   std::string &failure);
    /// Displacement rows of Eq. 4: ∫τ:∇N_a dV_0 − ∫N_a ρb dV_{n+1}.
    void add_displacement_rows(const CellScratch &scratch, const Tensor<1, dim> &body_force,
                               double *cell_rhs) const;
    /// K_uu (material, geometric, body force), K_up and K_pu.
    void add_displacement_tangent(const CellScratch &scratch, const Tensor<1, dim> &body_force,
                                  double *K) const;
    /// K_pp: −∫N_a N_b/κ and the PPP term of Section 2.2, with its rows.
    void add_pressure_block(const CellScratch &scratch, bool with_matrix, double *K, double *cell_rhs) const;

    // ---- Newton–Raphson (newton_solver.cc)
    /// The last increment scaled to dt, the pressure, the prescribed values.
    void set_initial_guess(double dt, bool extrapolate);
    /// |δu| / max(|Δu|, floor) of a Newton correction du.
    double relative_correction(const dealii::Vector<double> &du) const;
    /// The failure message of a step that did not converge, with the vertex
    /// of the largest out-of-balance force.
    void describe_nonconvergence(NewtonReport &report) const;
    /// The vertex with the largest displacement residual of the last
    /// assembly: index (−1 if none), that residual's norm, and its trial
    /// position x_n + Δu.
    struct LargestResidual
    {
      int        vertex = -1;
      double     norm   = 0;
      Point<dim> position;
    };
    LargestResidual largest_nodal_residual() const;
    /// x_n + Δu of vertex v at the iterate `solution`.
    Point<dim> trial_position(unsigned int v) const;
    /// The trace record of the last assembly (iteration `it`).
    NewtonIterate iterate_record(unsigned int it, NewtonIterate::Outcome outcome, double r,
                                 double step_length) const;
    /// The trace record of an iterate not assembled because it inverts
    /// `cell`: where that cell lies.
    NewtonIterate inverted_record(unsigned int it, NewtonIterate::Outcome outcome, unsigned int cell,
                                  double step_length) const;
    /// du = −K⁻¹ R, the linear solve to a relative residual tied to the
    /// Newton residual r (inexact Newton where the factors are reused;
    /// `reuse_factors` false: a new factorization). Returns why it failed
    /// (empty: solved).
    std::string solve_linear(dealii::Vector<double> &du, double r, bool reuse_factors);
    /// 'amg': the block-preconditioned GMRES of x = A⁻¹ b (scaled system,
    /// `scaling` = D^{-1/2}) to a relative residual η, on the kept AMG
    /// hierarchies if `reuse`, or a factorization where GMRES does not get
    /// there. Returns why neither solved (empty: solved), the same on every
    /// rank.
    std::string solve_block_preconditioned(Epetra_CrsMatrix &A, const Epetra_Vector &scaling, const double *b,
                                           double *x, double eta, bool reuse);
    BlockSaddlePointSolver block_solver;
    std::string            linear_solver; ///< SolverParameters::linear_solver, 'auto' resolved
    bool                   block_layout_current   = false; ///< reset by setup() and commit()
    unsigned int           block_solver_fallbacks = 0;
    /// contact_measure = boundary measure, interior vertices filled in.
    void update_contact_measure();
    /// 'umfpack': the direct solver, its symbolic factorization kept per
    /// mesh, its numeric factors reused by GMRES across Newton iterations.
    LuReuseSolver umfpack;

    const ConstitutiveModel &model;
    const SolverParameters  &parameters;

    Triangulation<dim>       *tria = nullptr;
    /// The cells this rank integrates, the rows it owns (all on one rank).
    CellPartition             partition;
    FESystem<dim>             fe;
    MappingFE<dim>            mapping;
    /// Degree 2 (dim+1 points): exact for the P1×P1 pressure terms; the
    /// material points where the history lives (doc/performance.md: one
    /// centroid point per cell was measured and rejected).
    QGaussSimplex<dim>        quadrature;
    QGaussSimplex<dim - 1>    face_quadrature;
    DoFHandler<dim>           dof_handler;
    AffineConstraints<double> constraints;         // homogeneous, for corrections
    std::vector<std::pair<types::global_dof_index, double>> prescribed; // Δu values
    std::vector<char>         constrained; // 1 at the DoFs of `prescribed`

    TrilinosWrappers::SparseMatrix matrix;
    dealii::Vector<double>         solution;       // (Δu, p) of the current step
    dealii::Vector<double>         previous_step;  // (Δu, p) of the last step, for extrapolation
    double                         previous_dt = 0, last_dt = 0;
    dealii::Vector<double>         residual;       // assembled with reactions
    dealii::Vector<double>         internal_force; // residual before constraints

    /// Per cell DoF: its component and node (P1: node = vertex of the cell).
    std::vector<unsigned int> comp, node;
    /// Per entry (a1 b1 a2 b2) of the dim×dim block of the moduli: its raw
    /// index in a SymmetricTensor<4,3>, and 𝕀 + its transpose there.
    std::array<unsigned int, dim * dim * dim * dim> c_dev_raw_entry;
    std::array<double, dim * dim * dim * dim>       two_identity;
    /// P1 shape values at the quadrature points of the reference simplex.
    std::vector<std::array<double, dim + 1>> N_ref;
    /// CSR layout of the tangent and the position of every local matrix
    /// entry: assembly writes there directly.
    P1CsrLayout layout;
    bool        layout_prepared = false; ///< by prepare_layout(), for the next setup()
    /// The cells by active_cell_index(), and the per-cell results of the
    /// parallel assembly in that order: local matrices (row-major), local
    /// residuals and volume scales per local DoF, volumes, failure messages.
    std::vector<typename DoFHandler<dim>::active_cell_iterator> cells;
    std::vector<double>      cell_matrices, cell_residuals, cell_volume_scales, cell_volumes;
    std::vector<std::string> cell_failures;

    /// Per cell, what depends on the configuration x_n only and so is the
    /// same in every assembly of a step: ∇_X N, det J_K and the vertices.
    /// Recomputed at the first assembly after setup() or commit() (the only
    /// places where the mesh moves; the vertices of the triangulation must
    /// not be moved behind this class's back).
    struct CellGeometry
    {
      std::array<Tensor<1, dim>, dim + 1> grad_X;
      double                              det_jacobian = 0;
      std::array<unsigned int, dim + 1>   vertices{};
    };
    std::vector<CellGeometry> cell_geometry;
    bool                      cell_geometry_current = false;
    std::vector<MaterialState> committed, trial;
    /// Per material point, see StaticYieldMemo (keyed, so never stale).
    std::vector<StaticYieldMemo> yield_memo;
    std::vector<std::array<types::global_dof_index, n_components>> vertex_to_dof;
    std::vector<std::vector<unsigned int>>                       boundary_vertices_by_id;
    std::vector<std::uint64_t>                                   vertex_tags;
    std::vector<double>                                          boundary_measure;
    std::vector<double>                                          contact_measure; // boundary or interior
    double                                                       interior_contact_measure = 0;
    std::vector<Tensor<1, dim>>                                  vertex_du;
    std::vector<double>                                          vertex_p;
    const std::vector<double> *temperature = nullptr;
    double                     uniform_temperature = 293.15;
    double                     length_scale = 1; ///< mean cell size
    /// |R_u|, |R_p| of the last assembly and their scales.
    std::array<double, 4>      last_residual_norms{};
    bool                       iteration_trace = false;
    Tensor<1, dim>             total_contact_force;
  };
} // namespace pfem_cut
