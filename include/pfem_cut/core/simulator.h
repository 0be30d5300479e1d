#pragma once

#include <deal.II/base/parameter_handler.h>
#include <deal.II/base/data_out_base.h>
#include <deal.II/base/timer.h>
#include <deal.II/grid/tria.h>

#include <pfem_cut/constitutive/constitutive_model.h>
#include <pfem_cut/contact/penalty_contact.h>
#include <pfem_cut/contact/rigid_tool.h>
#include <pfem_cut/core/run_parameters.h>
#include <pfem_cut/geometry/initial_geometry.h>
#include <pfem_cut/mechanics/boundary_conditions.h>
#include <pfem_cut/mechanics/mixed_mechanics.h>
#include <pfem_cut/pfem/particle_cloud.h>
#include <pfem_cut/pfem/remesher.h>
#include <pfem_cut/thermal/staggered_thermal.h>
#include <pfem_cut/thermal/thermal_parameters.h>

#include <fstream>
#include <sstream>
#include <array>
#include <memory>
#include <string>
#include <vector>

namespace pfem_cut
{
  /// Declares every parameter of the program (the --print-parameters set).
  void declare_all_parameters(ParameterHandler &prm);

  /**
   * One scene: reads the parameters, owns the mesh and the physics modules,
   * and runs the time loop of Section 3 (points 1–8):
   *
   *   [remesh: smooth Gauss→nodes, particles, Delaunay + α-shape + quality
   *    + refinement, rebuild, nodes→Gauss]  (every `Remeshing/Interval` steps)
   *   mechanical Newton step at frozen temperature, with tool contact
   *   commit (mesh → x_{n+1}),  thermal step (Eq. 5 heat),  output.
   *
   * Only what the scene switches on exists: no remesher with Interval = 0,
   * no tool or contact without `Physics/Rigid tool`, no temperature DoFs
   * without `Thermal/Enabled`.
   *
   * Parsing and checking happen in the constructor, so that bad input fails
   * before any output is written.
   */
  template <int dim>
  class Simulator
  {
  public:
    explicit Simulator(ParameterHandler &prm);
    ~Simulator();
    /// Runs all steps; returns the process exit code (0 = success).
    int run();

  private:
    /// PFEM points 1–7 (Section 3); returns false with `message` on failure.
    /// Keeps the state before it in `before_remesh`.
    bool remesh(std::string &message);
    /// Puts back the mesh and every field as they were before the last
    /// remesh (the converged state of the previous step).
    void undo_remesh();
    /// Contact/Interior particles: the contact measure of interior vertices.
    void set_interior_contact();
    void write_fields(unsigned int step) const;
    void write_summary(const std::string &status) const;
    void write_force_row(unsigned int step, unsigned int iterations);
    double validation_value() const;
    double pressure_roughness() const;
    void   log(const std::string &line) const;

    ParameterHandler                     &prm;
    RunParameters                         run_parameters;
    GeometryParameters                    geometry;
    MechanicalBoundaryConditions<dim>     bc;
    SolverParameters                      solver_parameters;
    ValidationParameters                  validation;
    RemeshParameters                      remesh_parameters;
    ThermalParameters                     thermal_parameters;
    ToolParameters                        tool_parameters;
    ContactParameters                     contact_parameters;
    std::unique_ptr<ConstitutiveModel>    model;
    Triangulation<dim>                    tria;
    std::unique_ptr<MixedMechanics<dim>>  mechanics;
    std::unique_ptr<StaggeredThermal<dim>> thermal;
    std::unique_ptr<Remesher<dim>>        remesher;
    std::unique_ptr<RigidTool<dim>>       tool;
    std::unique_ptr<PenaltyContact<dim>>  contact;
    std::unique_ptr<ToolOutput<dim>>      tool_output;

    /// Boundary-tag masks of the particles (the initial geometry's ids).
    std::vector<std::uint64_t> particle_tags;
    /// Per-vertex total displacement (the particles' displacement field).
    std::vector<Tensor<1, dim>> displacement;
    double                      initial_measure = 0;
    unsigned int                n_bodies = 1;

    /// The converged state of the previous step on its own mesh, kept by
    /// remesh(): a step that fails on the new mesh is retried on this one
    /// (Time/Retry without remesh).
    struct Checkpoint
    {
      SimplexMesh<dim>            mesh;
      std::vector<MaterialState>  states;
      std::vector<Tensor<1, dim>> increment, displacement;
      std::vector<double>         pressure, temperature;
      std::vector<std::uint64_t>  tags;
      unsigned int                bodies = 1;
    } before_remesh;
    unsigned int remeshes_undone = 0;

    double       time = 0;
    unsigned int steps_done = 0, newton_total = 0, cut_backs = 0, remeshes = 0;
    /// Line-search halvings of the accepted steps' Newton iterations.
    unsigned int line_search_cuts = 0;
    unsigned int mispredicted_assemblies = 0; ///< NewtonReport::extra_assemblies, summed
    unsigned int particles_inserted = 0, particles_removed = 0;
    /// Of particles_inserted: put into grown material (Remeshing/Preserve material).
    unsigned int particles_inserted_preserving = 0;
    unsigned int bodies_merged = 0; ///< RemeshReport::bodies_merged, summed over the run
    double       max_remesh_measure_change = 0;
    double       wall_seconds = 0;
    double       last_dt = 0;
    /// (tool displacement, cutting force, feed force) per step [m, N, N].
    std::vector<std::array<double, 3>> force_history;
    double       max_penetration = 0;
    mutable std::ostringstream timer_text;
    mutable TimerOutput timer;
    /// Remesher's own sub-phases, summed over the run [s]: Delaunay,
    /// α-shape + quality control, the rest (refinement, bodies, output mesh).
    std::array<double, 3> remesh_seconds{};
    /// Top of the initial workpiece (the free surface the tool cuts) [m].
    double surface_y = 0;
    mutable std::ofstream log_file, statistics_file, forces_file;
    mutable std::vector<std::pair<double, std::string>> pvd_records;
    mutable std::vector<XDMFEntry>                      xdmf_entries;
  };

  /// Creates and runs the scene in `prm` with the Dimension it names.
  int run_scene(ParameterHandler &prm);
} // namespace pfem_cut
