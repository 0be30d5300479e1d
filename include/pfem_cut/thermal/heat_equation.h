#pragma once

#include <deal.II/base/quadrature_lib.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/fe/fe_simplex_p.h>
#include <deal.II/fe/mapping_fe.h>
#include <deal.II/grid/tria.h>
#include <deal.II/lac/affine_constraints.h>
#include <deal.II/lac/trilinos_sparse_matrix.h>
#include <deal.II/lac/vector.h>

#include <pfem_cut/constitutive/material_state.h>
#include <pfem_cut/linear_algebra/p1_csr_layout.h>
#include <pfem_cut/mechanics/cell_partition.h>
#include <pfem_cut/linear_algebra/umfpack_csr.h>
#include <pfem_cut/base/newton_report.h>
#include <pfem_cut/thermal/thermal_parameters.h>

#include <memory>
#include <string>
#include <functional>
#include <limits>
#include <vector>

namespace pfem_cut
{
  /**
   * Plastic heat of Eq. 5 at the mechanics' quadrature points:
   * D_int = χ σ_y ξ̇ [W/m³], same index as MixedMechanics::states()
   * (cell->active_cell_index() * n_q + q). Elastic points have ξ̇ = 0 and
   * give 0.
   */
  std::vector<double> heat_source_from_states(const std::vector<MaterialState> &states, double chi);

  /// Outcome of one heat solve: the Newton history plus an energy account.
  struct ThermalReport : NewtonReport
  {
    /// ∫ D dV · Δt over the body [J in 3D, J/m in 2D].
    double heat_generated = 0.0;
    /// Heat that left through the boundary during the step (flux and
    /// convection; Dirichlet reactions not included) [J or J/m].
    double heat_lost = 0.0;
    /// Part of heat_generated not added because it would heat a node past
    /// the melting temperature (set_melting_temperature(); the nodal source
    /// clip of solve()) [J or J/m].
    double heat_clipped_at_melting = 0.0;
    /// Heat taken out by the post-solve guard θ_i ≤ T_melt, Σ m_i (θ_i − T_melt)
    /// over the nodes it lowers [J or J/m]. Balance of a step:
    /// Δ∫ρcθ = heat_generated − heat_clipped_at_melting − heat_removed_above_melting − heat_lost.
    double heat_removed_above_melting = 0.0;
    /// Nodes the guard lowered to T_melt.
    unsigned int nodes_lowered_to_melting = 0;
    /// Wall time of assembly and linear solves [s].
    double assembly_seconds = 0.0, solve_seconds = 0.0;
  };

  /**
   * The energy equation of Eq. 1 (third line), discretized as Eqs. 3–4 and
   * integrated in time by backward Euler (Section 2.3):
   *
   *   R_i(θ) = ∫ N_i ρc(θ) (θ − θ_n)/Δt dV + ∫ k(θ) ∇N_i·∇θ dV − ∫ N_i D dV
   *            + ∫_Γq N_i q̄ dA + ∫_Γh N_i h (θ − T∞) dA = 0,
   *
   * for the nodal temperatures θ_{n+1}, θ = θ̄ on Γ_Dθ, solved by Newton with
   * the exact tangent dR/dθ. This is the *physical* form: plastic work heats
   * (see doc/thermal.md for its relation to the signs printed in Eq. 4).
   *
   * Staggered split (Section 2.3): the mechanical step is taken first at
   * frozen temperature; after its commit the mesh sits at x_{n+1} and this
   * class integrates on that current mesh with the heat source held fixed.
   *
   * Discretization: P1 on the same simplex Triangulation as MixedMechanics,
   * with the same MappingFE(FE_SimplexP(1)) and QGaussSimplex<dim>(2), so the
   * mechanics' quadrature-point values (the heat source) are used where they
   * were computed. Temperatures live on triangulation vertices (the PFEM
   * particles), so they survive a remesh by plain copying; setup() must be
   * called after every remesh.
   */
  template <int dim>
  class HeatEquation
  {
  public:
    explicit HeatEquation(const ThermalParameters &parameters);

    /// Replaces the constant ρc, k of the parameters by θ-dependent ones.
    void set_material(std::shared_ptr<const ThermalMaterial> material);
    const ThermalMaterial &get_material() const { return *material; }

    /**
     * The melting temperature T_melt of the workpiece: no node is heated
     * past it (doc/thermal.md, "Bound at the melting temperature"). With a
     * prescribed source (solve()) the nodal plastic heat is clipped,
     * f_i ≤ max(0, m_i (T_melt − θ_i^n)/Δt), m_i = ∫ρc N_i dV; after every
     * solve (both forms) a node left above T_melt is lowered to it. Both
     * amounts are reported (ThermalReport). Default +∞: no bound.
     */
    void   set_melting_temperature(double t_melt) { melting_temperature = t_melt; }
    double get_melting_temperature() const { return melting_temperature; }

    /// Distributes the temperature DoFs on `tria` (the mechanics' mesh; the
    /// caller keeps it alive). Call again after every remesh.
    void setup(const Triangulation<dim> &tria);

    /// On several MPI ranks: each rank integrates the cells `partition`
    /// gives it (the mechanics' partition of the same mesh, kept alive and
    /// rebuilt by the caller) and the sums are added over the ranks; the
    /// solve stays replicated. Null: every cell here.
    void set_cell_partition(const CellPartition *p) { partition = p; }

    /**
     * One backward-Euler step of length dt on the current mesh.
     *  heat_source_qp     D at the quadrature points [W/m³], index
     *                     cell*n_q + q (heat_source_from_states()), or empty
     *                     for no source;
     *  vertex_temperature in: θ_n per triangulation vertex; out: θ_{n+1}
     *                     (left unchanged if Newton fails);
     *  jacobian_qp        optional J = det F at the quadrature points: then
     *                     capacity and source are integrated over the
     *                     reference volume dV/J (ρ = ρ0/J, D per unit
     *                     reference volume, for Kirchhoff yield stresses);
     *                     null: both per unit current volume.
     */
    ThermalReport solve(double                     dt,
                        const std::vector<double> &heat_source_qp,
                        std::vector<double>       &vertex_temperature,
                        const std::vector<double> *jacobian_qp = nullptr);

    /// A heat source that depends on the temperature: D [W/m³] at
    /// quadrature point k (index cell*n_q + q) and temperature θ, and ∂D/∂θ.
    using SourceModel = std::function<double(std::size_t k, double theta, double &d_theta)>;

    /// As above with D(θ_{n+1}) evaluated in the Newton iteration (its
    /// derivative in the tangent): the backward-Euler source.
    ThermalReport solve_with_source_model(double                     dt,
                                          const SourceModel         &heat_source,
                                          std::vector<double>       &vertex_temperature,
                                          const std::vector<double> *jacobian_qp = nullptr);

    /// Temperature as a DoF vector of get_dof_handler() (for DataOut).
    void to_dof_vector(const std::vector<double> &vertex_temperature, dealii::Vector<double> &out) const;

    /// Total heat content ∫ρc θ dV on the current mesh (constant ρc; for
    /// energy checks) [J or J/m].
    double heat_content(const std::vector<double> &vertex_temperature) const;

    /// Linear solves so far: Jacobi–BiCGStab, and UMFPACK where BiCGStab
    /// did not converge in max_linear_iterations (solve_linear()).
    unsigned int iterative_solves = 0, direct_solves = 0;
    static constexpr unsigned int max_linear_iterations = 50;

    const DoFHandler<dim>  &get_dof_handler() const { return dof_handler; }
    const MappingFE<dim>   &get_mapping() const { return mapping; }
    const Quadrature<dim>  &get_quadrature() const { return quadrature; }
    unsigned int            n_q_points() const { return quadrature.size(); }
    std::size_t             n_dofs() const { return dof_handler.n_dofs(); }
    /// DoF of vertex v (numbers::invalid_dof_index for unused vertices).
    const std::vector<types::global_dof_index> &vertex_dofs() const { return vertex_to_dof; }

  private:
    /// Assembles R (and dR/dθ if with_matrix) at `theta`; returns the
    /// residual scale: the norm of the sum of the magnitudes of all
    /// contributions. round_off = 1e-14 ‖∫ρc|θ|N/Δt‖, the residual that is
    /// indistinguishable from zero.
    double assemble(double dt, const std::vector<double> &source, const SourceModel *source_model,
                    const std::vector<double> *jacobian, bool with_matrix, double &heat_generated,
                    double &heat_lost, double &round_off);
    /// The inputs and running sums of one assemble(), one cell's local
    /// system, and the fields at one quadrature point (heat_equation.cc).
    struct Assembly;
    struct CellScratch;
    struct PointValues;
    /// Volume terms of one cell: capacity, conduction, plastic heat.
    void integrate_cell(const typename DoFHandler<dim>::active_cell_iterator &cell, Assembly &as,
                        CellScratch &scratch) const;
    /// θ, ∇θ, weights, source and material at point q of the cell (k_q its
    /// index cell*n_q + q); adds the point's heat to as.heat_generated.
    PointValues point_values(Assembly &as, CellScratch &scratch, std::size_t k_q, unsigned int q,
                             double abs_det) const;
    /// The residual rows and dR/dθ of one point.
    void add_point_terms(const Assembly &as, const PointValues &pv, CellScratch &scratch) const;
    /// Flux and convection on boundary face f (Γ_Nθ); false: none there.
    bool integrate_face(const typename DoFHandler<dim>::active_cell_iterator &cell, unsigned int f,
                        Assembly &as, CellScratch &scratch) const;
    /// The local system into the CSR values, the residual and its scale.
    void add_local_system(unsigned int cell_index, Assembly &as, const CellScratch &scratch);
    /// The volume and boundary terms of this rank's cells (all cells on one
    /// rank), then, on several, the sums over the ranks.
    void assemble_cells(Assembly &as, CellScratch &scratch);
    ThermalReport solve_with(double dt, const std::vector<double> &source, const SourceModel *source_model,
                             std::vector<double> &vertex_temperature, const std::vector<double> *jacobian_qp);
    /// Sizes and signs of solve()'s inputs; throws ExcMessage.
    void check_solve_inputs(double dt, const std::vector<double> &heat_source_qp,
                            const std::vector<double> &vertex_temperature,
                            const std::vector<double> *jacobian_qp) const;
    /// m_i = ∫ρc(θ_n) N_i dV and f_i = ∫N_i D dV (per reference volume with
    /// J, as the capacity and the source of assemble()) into the members.
    void nodal_capacity_and_source(const std::vector<double> &source, const std::vector<double> *jacobian);
    /// The nodal source clip at T_melt: source_share_i = f_i^clipped / f_i;
    /// returns the clipped heat Σ(f_i − f_i^clipped)Δt.
    double clip_source_at_melting(double dt);
    /// The post-solve guard: θ_i ≤ T_melt at the free nodes; returns the heat
    /// removed and counts the nodes in `lowered`.
    double lower_to_melting(unsigned int &lowered);
    void   solve_linear(dealii::Vector<double> &delta);

    const ThermalParameters               &parameters;
    std::shared_ptr<const ThermalMaterial> material;

    const Triangulation<dim>  *tria = nullptr;
    FE_SimplexP<dim>           fe;
    MappingFE<dim>             mapping;
    QGaussSimplex<dim>         quadrature;
    QGaussSimplex<dim - 1>     face_quadrature;
    DoFHandler<dim>            dof_handler;
    /// The active cells by index, for the loop over a rank's cells.
    std::vector<typename DoFHandler<dim>::active_cell_iterator> cells;
    const CellPartition       *partition = nullptr;
    AffineConstraints<double>  constraints; // homogeneous: Newton corrections on Γ_Dθ vanish
    std::vector<std::pair<types::global_dof_index, double>> dirichlet;
    std::vector<types::global_dof_index> vertex_to_dof;

    TrilinosWrappers::SparseMatrix matrix;
    P1CsrLayout                    layout;  // positions of the cell matrices in `matrix`
    std::vector<char>              is_dirichlet;
    UmfpackCsr                     umfpack; // symbolic factorization per mesh
    dealii::Vector<double>         theta, theta_old, residual;

    double melting_temperature = std::numeric_limits<double>::infinity();
    /// Per DoF: m_i, f_i (nodal_capacity_and_source()) and the factor
    /// f_i^clipped / f_i on the prescribed source (1 where nothing is clipped).
    dealii::Vector<double> nodal_capacity, nodal_source, source_share;
  };
} // namespace pfem_cut
