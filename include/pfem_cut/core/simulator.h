#pragma once

#include <deal.II/base/parameter_handler.h>
#include <deal.II/base/timer.h>
#include <deal.II/grid/tria.h>

#include <pfem_cut/base/newton_report.h>
#include <pfem_cut/constitutive/constitutive_model.h>
#include <pfem_cut/contact/penalty_contact.h>
#include <pfem_cut/contact/rigid_tool.h>
#include <pfem_cut/contact/self_contact.h>
#include <pfem_cut/core/run_parameters.h>
#include <pfem_cut/core/time_step_control.h>
#include <pfem_cut/geometry/initial_geometry.h>
#include <pfem_cut/mechanics/boundary_conditions.h>
#include <pfem_cut/mechanics/mixed_mechanics.h>
#include <pfem_cut/output/checkpoint.h>
#include <pfem_cut/output/field_writer.h>
#include <pfem_cut/output/force_history.h>
#include <pfem_cut/output/newton_trace.h>
#include <pfem_cut/output/run_log.h>
#include <pfem_cut/output/statistics_writer.h>
#include <pfem_cut/output/summary_writer.h>
#include <pfem_cut/pfem/particle_fields.h>
#include <pfem_cut/pfem/pfem_step.h>
#include <pfem_cut/pfem/remesher.h>
#include <pfem_cut/thermal/staggered_thermal.h>
#include <pfem_cut/thermal/thermal_parameters.h>

#include <filesystem>
#include <memory>
#include <sstream>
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
   * Only what the scene switches on exists: no PFEM step with Interval = 0,
   * no tool or contact without `Physics/Rigid tool`, no temperature DoFs
   * without `Thermal/Enabled`.
   *
   * Parsing and checking happen in the constructor, so that bad input fails
   * before any output is written.
   *
   * Checkpoints (Output/Checkpoint interval, and on SIGINT/SIGTERM) hold the
   * state at the start of a step, before its remesh; a run constructed with
   * one continues from there and writes the same files as a run that was
   * never stopped (doc/user_guide.md, "Checkpoint and restart").
   */
  template <int dim>
  class Simulator
  {
  public:
    /// `resume_from`: a checkpoint of a run with these parameters, which
    /// run() continues (empty: a new run).
    explicit Simulator(ParameterHandler &prm, std::filesystem::path resume_from = {});
    ~Simulator();
    /// Runs all steps; returns the process exit code (0 = success, 1 =
    /// failed, 128 + signal = stopped by SIGINT/SIGTERM).
    int run();

  private:
    /// The rigid tool and its contact, and the workpiece surface it cuts.
    void set_up_tool(const SimplexMesh<dim> &mesh);
    /// The PFEM step with the fields the particles carry.
    void set_up_pfem(std::vector<std::uint64_t> boundary_tags);
    /// Contact on a new mesh: the contact measure of interior vertices
    /// (Contact/Interior particles) and the boundary segments of the
    /// self-contact.
    void set_interior_contact();
    /// What every new mesh needs once the mechanics are set up on it.
    void on_new_mesh();
    /// The physics' nodal fields, as the particles carry them.
    std::vector<ParticleFieldCarrier<dim> *> field_carriers() const;

    /// The output folder, its files' headers and the log; `resumed`: the
    /// files of the checkpoint's run are continued instead.
    void open_output(const CheckpointState<dim> *resumed);
    void log_scene() const;
    /// PFEM points 1–7 before this step; false with `failure` set.
    bool remesh(std::string &failure);
    NewtonReport solve_mechanics(double dt);
    /// The start of the step's log line: time, Δt, Newton residuals.
    std::string step_line(double dt, const NewtonReport &report) const;
    /// Sets up the retry of a failed attempt; false (with `failure` set) if
    /// the step failed at the minimum Δt.
    bool retry_failed_step(double dt, NewtonReport &report, const std::string &line, std::string &failure);
    /// Commits the converged step and runs the thermal step; false with
    /// `failure` set if the heat equation fails.
    bool advance_time(double dt, const NewtonReport &report, std::string &failure);
    /// The step's log line, statistics, forces and snapshots.
    void postprocess(const NewtonReport &report, const std::string &line);
    /// Final files and log lines; returns the exit code.
    int finish();
    /// Logs the error, writes the summary; returns the exit code.
    int fail(const std::string &why);

    // ---- checkpoints (simulator_checkpoint.cc)
    /// Whether this step starts with a checkpoint (Output/Checkpoint interval).
    bool checkpoint_due() const;
    /// Writes the checkpoint of the state at the start of the next step.
    void save_checkpoint();
    CheckpointState<dim> checkpoint_state() const;
    /// Puts the run into the state of `checkpoint`.
    void restore(const CheckpointState<dim> &checkpoint);
    /// Whether a stop signal ends the run after this step: at once, or in a
    /// scene that remeshes every few steps, before the next remesh.
    bool stop_now();
    /// After a stop signal: checkpoint, last snapshot, summary; returns the
    /// exit code 128 + signal.
    int interrupt(int signal);

    void      write_fields(unsigned int snapshot_step);
    RunTotals run_totals() const;
    double    force_scale() const { return dim == 2 ? run_parameters.thickness : 1.0; }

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
    std::unique_ptr<RigidTool<dim>>       tool;
    std::unique_ptr<PenaltyContact<dim>>  contact;
    std::unique_ptr<SelfContact<dim>>     self_contact;
    /// What the Newton solve sees: the tool's contact and self-contact.
    NodalContributionSum<dim>             nodal_forces;

    /// Per-vertex total displacement (the particles' displacement field).
    std::vector<Tensor<1, dim>>                   displacement;
    std::unique_ptr<MechanicsParticleFields<dim>> mechanics_fields;
    std::unique_ptr<ThermalParticleFields<dim>>   thermal_fields;
    /// The particles' own material states (Remeshing/State transfer = increment).
    std::unique_ptr<ParticleStateHistory<dim>>    state_history;
    std::unique_ptr<PfemStep<dim>>                pfem;
    /// Top of the initial workpiece (the free surface the tool cuts) [m].
    double surface_y = 0;

    TimeStepControl time_step{RunParameters()};
    double          time = 0, last_dt = 0;
    unsigned int    step = 0; ///< accepted steps
    unsigned int    attempts_at_step = 0; ///< Newton solves of the step being taken
    RunTotals       totals;
    /// The checkpoint run() continues from (empty: none).
    std::filesystem::path resume_from;
    unsigned int          last_checkpoint_step = 0;
    bool                  stop_deferred        = false; ///< logged that a stop waits for the remesh
    int                   stop_signal          = 0;     ///< the signal all ranks stop for (stop_now())
    /// Wall time of the run before the checkpoint it continues from [s].
    double wall_seconds_before = 0;

    mutable std::ostringstream timer_text;
    mutable TimerOutput        timer;
    Timer                      wall;
    RunLog                     log{false};
    std::unique_ptr<StatisticsWriter<dim>> statistics;
    std::unique_ptr<ForceHistory<dim>>     forces;
    std::unique_ptr<NewtonTrace>           newton_trace;
    std::unique_ptr<FieldWriter<dim>>      fields;
    std::unique_ptr<SummaryWriter<dim>>    summary;
  };

  /// Creates and runs the scene in `prm` with the Dimension it names,
  /// continuing from `resume_from` if it is not empty.
  int run_scene(ParameterHandler &prm, const std::filesystem::path &resume_from = {});
} // namespace pfem_cut
