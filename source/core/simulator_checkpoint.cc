// The checkpoints of the time loop: what a run stores to be continued, and
// how it is put back.
//
// A checkpoint holds the state at the start of a step. In a PFEM scene it is
// written at a step that starts with a remesh (Section 3, point 1), where the
// state is smallest and complete: the remesh keeps the converged mesh x_n,
// its material points and the particles' nodal fields and rebuilds
// everything else (DoFs, matrices and their factorizations, the yield memo)
// from them. The restored run rebuilds the triangulation with the stored
// cells in their stored order, so that vertex, cell and DoF numbering, the
// smoothing of point 1 and with them every later number are those of the
// run that was stopped.
#include <pfem_cut/base/mpi_ranks.h>
#include <pfem_cut/core/simulator.h>
#include <pfem_cut/core/stop_request.h>

#include <csignal>
#include <iomanip>
#include <sstream>

namespace pfem_cut
{
  template <int dim>
  bool
  Simulator<dim>::checkpoint_due() const
  {
    const unsigned int interval = run_parameters.checkpoint_interval;
    // A retry does not write again: the state of its first attempt is stored.
    return interval > 0 && step >= last_checkpoint_step + interval && !time_step.step_remeshed() &&
           (!pfem || pfem->due(step));
  }

  template <int dim>
  void
  Simulator<dim>::save_checkpoint()
  {
    TimerOutput::Scope          scope(timer, "checkpoint");
    last_checkpoint_step = step;
    if (!is_output_rank())
      return; // the state is the same on every rank: rank 0 stores it
    const std::filesystem::path file = write_checkpoint(checkpoint_state(), run_parameters.output_directory);
    log("wrote " + file.filename().string());
  }

  template <int dim>
  CheckpointState<dim>
  Simulator<dim>::checkpoint_state() const
  {
    CheckpointState<dim> c;
    std::ostringstream   parameters;
    prm.print_parameters(parameters, ParameterHandler::PRM);
    c.parameters          = parameters.str();
    c.step                = step;
    c.time                = time;
    c.last_dt             = last_dt;
    c.next_dt             = time_step.current();
    c.totals              = run_totals();
    c.totals.wall_seconds = wall_seconds_before + wall.wall_time();

    c.mesh   = simplex_mesh_of(tria);
    c.states      = mechanics->states();
    c.yield_memos = mechanics->yield_memos();
    const std::vector<ParticleFieldCarrier<dim> *> carriers = field_carriers();
    c.particles = ParticleCloud<dim>(carried_field_names(carriers));
    c.particles.resize(tria.n_vertices());
    c.particles.positions = tria.get_vertices();
    if (pfem)
      c.particles.boundary_tags = pfem->particle_boundary_tags();
    for (const auto *carrier : carriers)
      carrier->pack(c.particles);
    if (pfem)
      c.bodies = pfem->n_bodies(), c.pfem_statistics = pfem->statistics();
    c.previous_dt = mechanics->previous_step_length();

    c.layout_predictions = {{mechanics->layout_predictions_used, mechanics->layout_predictions_failed}};
    c.mechanics_seconds  = {{mechanics->assembly_seconds, mechanics->solve_seconds, mechanics->contact_seconds}};
    const LuReuseSolver::Statistics &lu = mechanics->linear_solve_statistics();
    c.linear_solves = {{lu.factorizations, lu.reused_solves, lu.gmres_iterations, lu.rejected_reuses}};
    if (const auto *heat = thermal->heat_equation())
      c.heat_solves = {{heat->iterative_solves, heat->direct_solves}};
    if (forces)
      {
        c.force_history   = forces->rows();
        c.max_penetration = forces->max_penetration();
        c.forces_bytes    = forces->bytes();
      }
    c.statistics_bytes = statistics->bytes();
    if (newton_trace)
      c.newton_trace_bytes = newton_trace->bytes();
    c.snapshot_series  = fields->series();
    return c;
  }

  template <int dim>
  void
  Simulator<dim>::restore(const CheckpointState<dim> &c)
  {
    // The mesh and the physics on it, as a remesh leaves them (PfemStep).
    rebuild_triangulation(c.mesh, tria);
    if (self_contact)
      mechanics->set_vertex_couplings(self_contact_couplings(c.mesh));
    if (pfem)
      mechanics->set_vertex_tags(c.particles.boundary_tags);
    mechanics->setup(tria);
    on_new_mesh();
    AssertThrow(c.states.size() == tria.n_active_cells() * mechanics->n_q_points(),
                ExcMessage("checkpoint: the material points do not match the cells"));
    mechanics->states() = c.states;
    if (c.yield_memos.size() == c.states.size())
      mechanics->yield_memos() = c.yield_memos;
    for (auto *carrier : field_carriers())
      carrier->unpack(c.particles);
    mechanics->restore_previous_step_length(c.previous_dt);
    if (pfem)
      pfem->restore(c.particles.boundary_tags, c.bodies, c.pfem_statistics);

    // The counters and the output so far.
    mechanics->layout_predictions_used   = c.layout_predictions[0];
    mechanics->layout_predictions_failed = c.layout_predictions[1];
    mechanics->assembly_seconds          = c.mechanics_seconds[0];
    mechanics->solve_seconds             = c.mechanics_seconds[1];
    mechanics->contact_seconds           = c.mechanics_seconds[2];
    mechanics->set_linear_solve_statistics(
      {c.linear_solves[0], c.linear_solves[1], c.linear_solves[2], c.linear_solves[3]});
    if (auto *heat = thermal->heat_equation())
      heat->iterative_solves = c.heat_solves[0], heat->direct_solves = c.heat_solves[1];
    step                 = c.step;
    time                 = c.time;
    last_dt              = c.last_dt;
    totals               = c.totals;
    wall_seconds_before  = c.totals.wall_seconds;
    last_checkpoint_step = step;
    time_step.restore(c.next_dt, c.totals.cut_backs);
    if (forces)
      forces->restore(c.force_history, c.max_penetration);
    if (!is_output_rank())
      return;
    fields->restore_series(c.snapshot_series);
    const unsigned int later = remove_snapshots_after(run_parameters.output_directory, fields->last_snapshot());
    std::ostringstream line;
    line << "continued from " << resume_from.filename().string() << ": step " << step << ", t = "
         << std::scientific << std::setprecision(4) << time << ", " << tria.n_vertices() << " nodes";
    if (later > 0)
      line << "; removed " << later << " snapshot files written after it";
    log(line.str());
  }

  template <int dim>
  bool
  Simulator<dim>::stop_now()
  {
    // On several ranks all stop at the same step (a signal may reach them
    // at different times).
    stop_signal = Utilities::MPI::max(StopRequest::signal(), run_communicator());
    if (stop_signal == 0 || time_step.finished(time))
      return false;
    // Between two remeshes the solvers keep more of the earlier steps on
    // this mesh than a checkpoint holds (e.g. UMFPACK's symbolic
    // factorization, made from the values of the mesh's first step): a run
    // continued from there agrees only to round-off (cut2d_short remeshing
    // every 3 steps: 5e-5 relative in Fc after 20 more steps). So the stop
    // waits for the next remesh, where all of that is rebuilt.
    if (!pfem || pfem->due(step))
      return true;
    if (!stop_deferred)
      log("stop requested: running on to step " +
          std::to_string((step / pfem->interval_steps() + 1) * pfem->interval_steps()) +
          ", before the next remesh, for a checkpoint that continues exactly");
    stop_deferred = true;
    return false;
  }

  template <int dim>
  int
  Simulator<dim>::interrupt(int signal)
  {
    log(std::string("stopped by ") + (signal == SIGINT ? "SIGINT" : "SIGTERM") + " after step " +
        std::to_string(step) + ": continue with pfem_cut --resume " + run_parameters.output_directory);
    // The checkpoint first: the snapshot below is not part of the series
    // that the continued run writes.
    save_checkpoint();
    if (!is_output_rank())
      return 128 + signal;
    if (run_parameters.output_interval > 0 && fields->last_snapshot() != step)
      write_fields(step);
    if (run_parameters.write_hdf5 && forces)
      forces->write_hdf5(std::filesystem::path(run_parameters.output_directory) / "forces.h5");
    totals.wall_seconds = wall_seconds_before + wall.wall_time();
    summary->write("interrupted", run_totals(), time);
    return 128 + signal;
  }

  template bool                 Simulator<2>::checkpoint_due() const;
  template bool                 Simulator<3>::checkpoint_due() const;
  template void                 Simulator<2>::save_checkpoint();
  template void                 Simulator<3>::save_checkpoint();
  template CheckpointState<2>   Simulator<2>::checkpoint_state() const;
  template CheckpointState<3>   Simulator<3>::checkpoint_state() const;
  template void                 Simulator<2>::restore(const CheckpointState<2> &);
  template void                 Simulator<3>::restore(const CheckpointState<3> &);
  template bool                 Simulator<2>::stop_now();
  template bool                 Simulator<3>::stop_now();
  template int                  Simulator<2>::interrupt(int);
  template int                  Simulator<3>::interrupt(int);
} // namespace pfem_cut
