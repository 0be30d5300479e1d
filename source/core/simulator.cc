#include <pfem_cut/base/checked_output.h>
#include <pfem_cut/base/input_error.h>
#include <pfem_cut/base/mpi_ranks.h>
#include <pfem_cut/contact/tool_edge_size.h>
#include <pfem_cut/core/boundary_id_check.h>
#include <pfem_cut/core/memory_estimate.h>
#include <pfem_cut/core/simulator.h>
#include <pfem_cut/core/stop_request.h>
#include <pfem_cut/output/scene_quantities.h>

#include <deal.II/base/multithread_info.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>

namespace pfem_cut
{
  namespace
  {
    /// The first dim coordinates of a NewtonReport position.
    template <int dim>
    Point<dim>
    point_of(const std::array<double, 3> &x)
    {
      Point<dim> p;
      for (unsigned int d = 0; d < dim; ++d)
        p[d] = x[d];
      return p;
    }
  } // namespace

  void
  declare_all_parameters(ParameterHandler &prm)
  {
    RunParameters::declare_parameters(prm);
    GeometryParameters::declare_parameters(prm);
    MechanicalBoundaryConditions<3>::declare_parameters(prm);
    SolverParameters::declare_parameters(prm);
    ConstitutiveModelFactory::declare_parameters(prm);
    ValidationParameters::declare_parameters(prm);
    RemeshParameters::declare_parameters(prm);
    ThermalParameters::declare_parameters(prm);
    ToolParameters::declare_parameters(prm);
    ContactParameters::declare_parameters(prm);
  }

  template <int dim>
  Simulator<dim>::Simulator(ParameterHandler &prm, std::filesystem::path resume_from)
    : prm(prm)
    , resume_from(std::move(resume_from))
    , timer(timer_text, TimerOutput::never, TimerOutput::wall_times)
  {
    run_parameters.parse_parameters(prm);
    geometry.parse_parameters(prm, dim);
    bc.parse_parameters(prm);
    solver_parameters.parse_parameters(prm);
    MultithreadInfo::set_thread_limit(solver_parameters.threads == 0 ? numbers::invalid_unsigned_int :
                                                                       solver_parameters.threads);
    validation.parse_parameters(prm);
    remesh_parameters.parse_parameters(prm);
    thermal_parameters.parse_parameters(prm);
    model = ConstitutiveModelFactory::create(prm);
    require_input(validation.quantity != "point displacement" || validation.point.size() == dim,
                  "Validation/Point", "needs " + std::to_string(dim) + " values");
    time_step = TimeStepControl(run_parameters);
    // Rank 0 writes the files and the terminal (base/mpi_ranks.h).
    log       = RunLog(run_parameters.quiet || !is_output_rank());

    check_output_directory(run_parameters.output_directory);
    check_memory(estimate_memory(geometry, dim), available_memory());
    const SimplexMesh<dim> mesh = make_initial_mesh<dim>(geometry);
    check_boundary_ids(mesh, bc, thermal_parameters, validation, remesh_parameters);
    if (run_parameters.rigid_tool)
      set_up_tool(mesh);
    if (remesh_parameters.interval > 0)
      remesh_parameters.check();

    build_triangulation(mesh, tria);
    mechanics = std::make_unique<MixedMechanics<dim>>(*model, solver_parameters);
    mechanics->record_iterations(run_parameters.write_newton_trace);
    mechanics->setup(tria);
    set_interior_contact();
    thermal = std::make_unique<StaggeredThermal<dim>>(thermal_parameters, *mechanics, tria, run_parameters.temperature);
    displacement.assign(tria.n_vertices(), Tensor<1, dim>());
    mechanics_fields = std::make_unique<MechanicsParticleFields<dim>>(*mechanics, displacement);
    if (thermal->enabled())
      thermal_fields = std::make_unique<ThermalParticleFields<dim>>(*thermal);
    if (remesh_parameters.interval > 0 &&
        remesh_parameters.state_transfer == RemeshParameters::StateTransfer::increment)
      state_history = std::make_unique<ParticleStateHistory<dim>>(*model);
    if (remesh_parameters.interval > 0)
      set_up_pfem(boundary_tags_of(mesh));
  }

  template <int dim>
  Simulator<dim>::~Simulator() = default;

  template <int dim>
  void
  Simulator<dim>::set_up_tool(const SimplexMesh<dim> &mesh)
  {
    tool_parameters.parse_parameters(prm);
    contact_parameters.parse_parameters(prm);
    tool    = std::make_unique<RigidTool<dim>>(tool_parameters);
    contact = std::make_unique<PenaltyContact<dim>>(*tool, contact_parameters);
    nodal_forces.add(contact.get());
    if (dim == 2 && contact_parameters.self_contact)
      {
        self_contact = std::make_unique<SelfContact<dim>>(contact_parameters, tool.get());
        nodal_forces.add(self_contact.get());
      }
    // The tool must start outside the workpiece and cut into it.
    tool->check_clear_of(surface_sample(mesh, 8));
    double y_min = 1e300, y_max = -1e300;
    for (const auto &v : mesh.vertices)
      y_min = std::min(y_min, v[1]), y_max = std::max(y_max, v[1]);
    surface_y = y_max;
    require_input(tool_parameters.tip_position[1] > y_min, "Tool/Tip position",
                  "the cutting depth " + std::to_string(y_max - tool_parameters.tip_position[1]) +
                    " m is larger than the block height " + std::to_string(y_max - y_min) + " m");
  }

  template <int dim>
  void
  Simulator<dim>::set_up_pfem(std::vector<std::uint64_t> boundary_tags)
  {
    pfem = std::make_unique<PfemStep<dim>>(remesh_parameters, tria, *mechanics, std::move(boundary_tags),
                                           run_parameters.retry_without_remesh_after > 0, timer);
    for (auto *carrier : field_carriers())
      pfem->add_fields(*carrier);
    pfem->set_new_mesh_hook([this]() { on_new_mesh(); });
    if (tool)
      attach_tool(*pfem, *tool, time, remesh_parameters);
    if (self_contact)
      pfem->set_vertex_couplings([](const SimplexMesh<dim> &mesh) { return self_contact_couplings(mesh); });
    if (is_output_rank())
      pfem->set_failure_dump((std::filesystem::path(run_parameters.output_directory) / "failed_remesh.txt").string(),
                           [this]() {
                             std::ostringstream t;
                             t << std::setprecision(17) << time;
                             return std::map<std::string, std::string>{{"time", t.str()}};
                           });
  }

  template <int dim>
  void
  Simulator<dim>::set_interior_contact()
  {
    if (contact && contact_parameters.interior_particles)
      mechanics->set_interior_contact_measure(mechanics->mean_face_measure());
    if (self_contact)
      self_contact->set_mesh(tria);
  }

  template <int dim>
  void
  Simulator<dim>::on_new_mesh()
  {
    set_interior_contact();
    if (!thermal->enabled())
      mechanics->set_temperature(nullptr, run_parameters.temperature);
  }

  template <int dim>
  std::vector<ParticleFieldCarrier<dim> *>
  Simulator<dim>::field_carriers() const
  {
    std::vector<ParticleFieldCarrier<dim> *> carriers{mechanics_fields.get()};
    if (thermal_fields)
      carriers.push_back(thermal_fields.get());
    if (state_history)
      carriers.push_back(state_history.get());
    return carriers;
  }

  template <int dim>
  int
  Simulator<dim>::run()
  {
    const std::unique_ptr<CheckpointState<dim>> resumed =
      resume_from.empty() ? nullptr : std::make_unique<CheckpointState<dim>>(read_checkpoint<dim>(resume_from));
    open_output(resumed.get());
    log_scene();
    if (resumed)
      restore(*resumed);
    else if (run_parameters.output_interval > 0)
      write_fields(0);
    const StopRequest stop_request;
    while (!time_step.finished(time))
      {
        std::string failure;
        // At the start of the step, before its remesh: the state is the
        // converged configuration and nothing else (simulator_checkpoint.cc).
        if (checkpoint_due())
          save_checkpoint();
        // PFEM points 1–7 every `Interval` steps (not again on a retry).
        if (pfem && pfem->due(step) && !time_step.step_remeshed() && !remesh(failure))
          return fail(failure);
        const double      dt     = time_step.next_step(time);
        NewtonReport      report = solve_mechanics(dt);
        const std::string line   = step_line(dt, report);
        if (!report.converged)
          {
            if (retry_failed_step(dt, report, line, failure))
              continue;
            return fail(failure);
          }
        if (!advance_time(dt, report, failure))
          return fail(failure);
        postprocess(report, line);
        if (stop_now())
          return interrupt(stop_signal);
      }
    return finish();
  }

  template <int dim>
  void
  Simulator<dim>::open_output(const CheckpointState<dim> *resumed)
  {
    namespace fs = std::filesystem;
    wall.restart();
    if (!is_output_rank())
      return; // no writers: every rank computes the same numbers
    const fs::path     out = run_parameters.output_directory;
    fs::create_directories(out);
    const unsigned int stale = resumed ? 0 : remove_stale_snapshots(out) + remove_checkpoints(out);
    write_file_checked(out / "parameters.prm",
                       [&](std::ostream &p) { prm.print_parameters(p, ParameterHandler::PRM); });
    log.open(out / "log.txt", resumed != nullptr);
    if (stale > 0)
      log("removed " + std::to_string(stale) + " snapshot and checkpoint files of an earlier run from " +
          out.string());
    statistics = std::make_unique<StatisticsWriter<dim>>(out / "statistics.csv", bc.reaction_ids, force_scale(),
                                                         resumed ? resumed->statistics_bytes : 0);
    if (tool)
      forces = std::make_unique<ForceHistory<dim>>(out, *tool, *contact, force_scale(),
                                                   resumed ? resumed->forces_bytes : 0);
    if (run_parameters.write_newton_trace)
      newton_trace =
        std::make_unique<NewtonTrace>(out / "newton_trace.csv", resumed ? resumed->newton_trace_bytes : 0);
    fields = std::make_unique<FieldWriter<dim>>(run_parameters, tria, *mechanics, *thermal, *model, displacement,
                                                tool.get());
    summary = std::make_unique<SummaryWriter<dim>>(out / "summary.json",
                                                   SummarySources<dim>{validation, tria, *mechanics, *thermal,
                                                                       displacement, timer, pfem.get(), tool.get(),
                                                                       forces.get(), surface_y});
  }

  template <int dim>
  void
  Simulator<dim>::log_scene() const
  {
    log("pfem_cut: " + std::to_string(dim) + "D, " + std::to_string(tria.n_active_cells()) + " cells, " +
        std::to_string(tria.n_vertices()) + " nodes, " + std::to_string(mechanics->n_dofs()) + " dofs" +
        (pfem ? ", PFEM remeshing every " + std::to_string(pfem->interval_steps()) + " step(s)" : "") +
        (tool ? ", rigid tool" : "") + (thermal->enabled() ? ", thermally coupled" : ", isothermal"));
  }

  template <int dim>
  bool
  Simulator<dim>::remesh(std::string &failure)
  {
    std::string message;
    if (!pfem->remesh(message))
      {
        failure = "step " + std::to_string(step + 1) + " at t = " + std::to_string(time) + ": " + message;
        return false;
      }
    time_step.remeshed();
    return true;
  }

  template <int dim>
  NewtonReport
  Simulator<dim>::solve_mechanics(double dt)
  {
    NewtonReport report;
    {
      TimerOutput::Scope scope(timer, "mechanics (Newton)");
      report = mechanics->solve_step(time, dt, bc, contact ? &nodal_forces : nullptr);
    }
    ++attempts_at_step;
    if (newton_trace)
      {
        if (tool)
          for (NewtonIterate &i : report.trace)
            i.largest_node_tool_distance = tool->signed_distance(point_of<dim>(i.largest_node_position), time + dt);
        newton_trace->write_attempt(step + 1, attempts_at_step, dt, report);
      }
    return report;
  }

  template <int dim>
  std::string
  Simulator<dim>::step_line(double dt, const NewtonReport &report) const
  {
    const double       end_time = time_step.end_time();
    std::ostringstream line;
    line << "step " << step + 1 << " (" << std::fixed << std::setprecision(1) << 100 * (time + dt) / end_time
         << "%)  t=" << std::scientific << std::setprecision(4) << time + dt << "  dt=" << std::setprecision(2) << dt
         << "  Newton " << report.iterations << ":";
    for (const double r : report.residuals)
      line << " " << std::setprecision(1) << r;
    if (self_contact && self_contact->n_active() > 0)
      line << "  self-contact " << self_contact->n_active() << " (" << std::setprecision(1)
           << self_contact->max_penetration() << " m)";
    return line.str();
  }

  template <int dim>
  bool
  Simulator<dim>::retry_failed_step(double dt, NewtonReport &report, const std::string &line, std::string &failure)
  {
    log(line);
    if (tool && report.worst_vertex >= 0)
      {
        std::ostringstream where;
        where << ", tool distance " << std::setprecision(3)
              << tool->signed_distance(point_of<dim>(report.worst_position), time + dt);
        report.failure += where.str();
      }
    const TimeStepControl::Retry retry = time_step.failed(dt);
    if (retry == TimeStepControl::Retry::on_mesh_before_remesh)
      pfem->undo();
    if (retry != TimeStepControl::Retry::give_up)
      {
        std::ostringstream cut;
        cut << "  cut-back " << time_step.cut_backs() << ": " << report.failure
            << (retry == TimeStepControl::Retry::on_mesh_before_remesh ?
                  "; retrying on the mesh before this step's remesh with dt = " :
                  "; retrying with dt = ")
            << std::scientific << std::setprecision(3) << time_step.current();
        log(cut.str());
        return true;
      }
    // The last converged state (after its remesh) is valid data and shows
    // where the run got stuck; the failed iterate is not kept.
    if (run_parameters.output_interval > 0 && step % run_parameters.output_interval != 0)
      {
        write_fields(step);
        log("wrote the last converged state (step " + std::to_string(step) + ") for inspection");
      }
    std::ostringstream msg;
    msg << "step " << step + 1 << " at t = " << time << " failed with dt = " << dt
        << " (the minimum): " << report.failure;
    failure = msg.str();
    return false;
  }

  template <int dim>
  bool
  Simulator<dim>::advance_time(double dt, const NewtonReport &report, std::string &failure)
  {
    mechanics->commit();
    for (unsigned int v = 0; v < displacement.size(); ++v)
      displacement[v] += mechanics->vertex_increment()[v];
    {
      TimerOutput::Scope  scope(timer, "thermal");
      const ThermalReport thermal_report = thermal->step(dt);
      if (!thermal_report.converged)
        {
          failure = "step " + std::to_string(step + 1) + ": the heat equation did not converge: " +
                    thermal_report.failure;
          return false;
        }
    }
    time += dt;
    last_dt = dt;
    ++step;
    totals.newton_iterations += report.iterations;
    totals.line_search_cuts += report.line_search_cuts;
    totals.extra_assemblies += report.extra_assemblies;
    totals.predictor_resets += report.predictor_resets;
    time_step.accepted(report.iterations);
    return true;
  }

  template <int dim>
  void
  Simulator<dim>::postprocess(const NewtonReport &report, const std::string &line)
  {
    const double       elapsed = wall_seconds_before + wall.wall_time();
    std::ostringstream tail;
    if (tool)
      tail << "  Fc=" << std::scientific << std::setprecision(3) << contact->cutting_force(force_scale()) << " N";
    tail << "  nodes " << tria.n_vertices() << "  ETA " << std::fixed << std::setprecision(0)
         << elapsed / time * (time_step.end_time() - time) << " s";
    log(line + tail.str());

    attempts_at_step = 0;
    TimerOutput::Scope scope(timer, "output");
    if (!is_output_rank())
      return;
    statistics->write_row(step, time, report.iterations, tria, *mechanics,
                          validation_value(validation, tria, displacement, *mechanics));
    if (forces)
      forces->write_row({step, report.iterations, tria.n_vertices(), tria.n_active_cells(), time, last_dt,
                         thermal->max_temperature(), self_contact ? self_contact->n_active() : 0u});
    if (run_parameters.output_interval > 0 &&
        (step % run_parameters.output_interval == 0 || time_step.finished(time)))
      write_fields(step);
  }

  template <int dim>
  void
  Simulator<dim>::write_fields(unsigned int snapshot_step)
  {
    if (fields)
      fields->write(snapshot_step, time, last_dt);
  }

  template <int dim>
  RunTotals
  Simulator<dim>::run_totals() const
  {
    RunTotals t  = totals;
    t.steps      = step;
    t.cut_backs  = time_step.cut_backs();
    return t;
  }

  template <int dim>
  int
  Simulator<dim>::fail(const std::string &why)
  {
    log("ERROR: " + why);
    totals.wall_seconds = wall_seconds_before + wall.wall_time();
    if (summary)
      summary->write("failed: " + why, run_totals(), time);
    return 1;
  }

  template <int dim>
  int
  Simulator<dim>::finish()
  {
    if (run_parameters.write_hdf5 && forces)
      forces->write_hdf5(std::filesystem::path(run_parameters.output_directory) / "forces.h5");
    totals.wall_seconds = wall_seconds_before + wall.wall_time();
    timer.print_summary();
    log(timer_text.str());
    log("mechanics: assembly " + std::to_string(mechanics->assembly_seconds) + " s, linear solve " +
        std::to_string(mechanics->solve_seconds) + " s");
    const RunTotals t = run_totals();
    if (summary)
      summary->write("completed", t, time);
    const unsigned int remeshes = pfem ? pfem->statistics().remeshes : 0,
                       undone   = pfem ? pfem->statistics().remeshes_undone : 0;
    log("done: " + std::to_string(t.steps) + " steps, " + std::to_string(t.newton_iterations) +
        " Newton iterations, " + std::to_string(t.cut_backs) + " cut-backs, " + std::to_string(remeshes) +
        " remeshes (" + std::to_string(undone) + " undone), " + std::to_string(t.wall_seconds) + " s");
    return 0;
  }

  template class Simulator<2>;
  template class Simulator<3>;

  int
  run_scene(ParameterHandler &prm, const std::filesystem::path &resume_from)
  {
    const unsigned int dim = prm.get_integer("Dimension");
    if (dim == 2)
      return Simulator<2>(prm, resume_from).run();
    return Simulator<3>(prm, resume_from).run();
  }
} // namespace pfem_cut
