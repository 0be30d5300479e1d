#include <pfem_cut/base/input_error.h>
#include <pfem_cut/contact/chip_thickness.h>
#include <pfem_cut/core/simulator.h>

#include <deal.II/base/multithread_info.h>
#include <deal.II/base/hdf5.h>
#include <deal.II/base/thread_management.h>
#include <deal.II/base/timer.h>
#include <pfem_cut/pfem/transfer.h>
#include <deal.II/numerics/data_out.h>

#include <filesystem>
#include <regex>
#include <iomanip>
#include <iostream>
#include <sstream>

namespace pfem_cut
{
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
  Simulator<dim>::Simulator(ParameterHandler &prm)
    : prm(prm)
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

    const SimplexMesh<dim> mesh = make_initial_mesh<dim>(geometry);
    initial_measure             = mesh.total_measure();
    particle_tags               = boundary_tags_of(mesh);

    if (run_parameters.rigid_tool)
      {
        tool_parameters.parse_parameters(prm);
        contact_parameters.parse_parameters(prm);
        tool    = std::make_unique<RigidTool<dim>>(tool_parameters);
        contact = std::make_unique<PenaltyContact<dim>>(*tool, contact_parameters);
        // The tool must start outside the workpiece and cut into it.
        tool->check_clear_of(mesh.vertices);
        double y_min = 1e300, y_max = -1e300;
        for (const auto &v : mesh.vertices)
          y_min = std::min(y_min, v[1]), y_max = std::max(y_max, v[1]);
        surface_y = y_max;
        require_input(tool_parameters.tip_position[1] > y_min, "Tool/Tip position",
                      "the cutting depth " + std::to_string(y_max - tool_parameters.tip_position[1]) +
                        " m is larger than the block height " + std::to_string(y_max - y_min) + " m");
      }
    if (remesh_parameters.interval > 0)
      remesher = std::make_unique<Remesher<dim>>(remesh_parameters);

    build_triangulation(mesh, tria);
    mechanics = std::make_unique<MixedMechanics<dim>>(*model, solver_parameters);
    mechanics->setup(tria);
    set_interior_contact();
    thermal = std::make_unique<StaggeredThermal<dim>>(thermal_parameters, *mechanics, tria, run_parameters.temperature);
    displacement.assign(tria.n_vertices(), Tensor<1, dim>());
  }

  template <int dim>
  Simulator<dim>::~Simulator() = default;

  template <int dim>
  bool
  Simulator<dim>::remesh(std::string &message)
  {
    TimerOutput::Scope scope(timer, "remeshing");
    if (run_parameters.retry_without_remesh_after > 0)
      {
        // The converged state on its own mesh, for undo_remesh().
        Checkpoint &c = before_remesh;
        c.mesh.vertices = tria.get_vertices();
        c.mesh.cells.clear();
        c.mesh.boundary_faces.clear();
        for (const auto &cell : tria.active_cell_iterators())
          {
            std::array<unsigned int, dim + 1> v;
            for (unsigned int k = 0; k <= dim; ++k)
              v[k] = cell->vertex_index(k);
            c.mesh.cells.push_back(v);
            for (const unsigned int f : cell->face_indices())
              if (cell->face(f)->at_boundary())
                {
                  typename SimplexMesh<dim>::BoundaryFace face;
                  for (unsigned int k = 0; k < dim; ++k)
                    face.vertices[k] = cell->face(f)->vertex_index(k);
                  face.id = cell->face(f)->boundary_id();
                  c.mesh.boundary_faces.push_back(face);
                }
          }
        c.states       = mechanics->states();
        c.increment    = mechanics->vertex_increment();
        c.pressure     = mechanics->vertex_pressure();
        c.displacement = displacement;
        c.temperature  = thermal->enabled() ? thermal->vertex_temperature() : std::vector<double>();
        c.tags         = particle_tags;
        c.bodies       = n_bodies;
      }
    // Points 1–3: smoothing Gauss → nodes; the particles carry everything.
    std::vector<std::string> names;
    for (unsigned int d = 0; d < dim; ++d)
      names.push_back(std::string("u") + "xyz"[d]);
    for (unsigned int d = 0; d < dim; ++d)
      names.push_back(std::string("du") + "xyz"[d]);
    names.push_back("p");
    if (thermal->enabled())
      names.push_back("T");
    ParticleCloud<dim> cloud(names);
    cloud.resize(tria.n_vertices());
    cloud.positions     = tria.get_vertices();
    cloud.boundary_tags = particle_tags;
    // The current cells, if the remesher keeps material that grew
    // (Remeshing/Preserve material; off in 3D by default).
    if (remesher->uses_previous_cells())
      {
        cloud.previous_cells.reserve(tria.n_active_cells() * (dim + 1));
        for (const auto &cell : tria.active_cell_iterators())
          for (const unsigned int v : cell->vertex_indices())
            cloud.previous_cells.push_back(cell->vertex_index(v));
      }
    for (unsigned int v = 0; v < cloud.size(); ++v)
      {
        double *f = cloud.fields_of(v);
        for (unsigned int d = 0; d < dim; ++d)
          {
            f[d]       = displacement[v][d];
            f[dim + d] = mechanics->vertex_increment()[v][d];
          }
        f[2 * dim] = mechanics->vertex_pressure()[v];
        if (thermal->enabled())
          f[2 * dim + 1] = thermal->vertex_temperature()[v];
      }
    {
      TimerOutput::Scope sub(timer, "remeshing: smoothing Gauss -> nodes");
      transfer::smooth_to_vertices(tria, mechanics->get_quadrature(), mechanics->states(), *model, cloud);
    }

    // Points 4–5: Delaunay, α-shape, quality control, refinement.
    double measure = 0;
    for (const auto &cell : tria.active_cell_iterators())
      measure += cell->measure();
    if (tool)
      remesher->set_obstacle([this](const Point<dim> &x) { return tool->signed_distance(x, time); });
    TimerOutput::Scope      sub_remesh(timer, "remeshing: Delaunay + alpha-shape + quality + refinement");
    const RemeshResult<dim> result =
      remesher->remesh(cloud, measure, n_bodies, transfer::plastic_power_field(cloud));
    sub_remesh.stop();
    remesh_seconds[0] += result.report.seconds_delaunay;
    remesh_seconds[1] += result.report.seconds_alpha;
    remesh_seconds[2] += result.report.seconds_total - result.report.seconds_delaunay - result.report.seconds_alpha;
    if (!result.report.success)
      {
        message = "remeshing failed: " + result.report.message;
        return false;
      }
    ++remeshes;
    particles_inserted += result.report.inserted;
    particles_inserted_preserving += result.report.inserted_preserving;
    bodies_merged += result.report.bodies_merged;
    particles_removed += result.report.particles_in + result.report.inserted - result.report.particles_out;
    max_remesh_measure_change = std::max(max_remesh_measure_change, std::abs(result.report.relative_change));
    n_bodies = result.report.bodies;

    // Point 6: rebuild the triangulation and transfer nodes → Gauss.
    TimerOutput::Scope sub_rebuild(timer, "remeshing: rebuild mesh + DoFs + matrix");
    // The mechanics' CSR layout and matrix follow from the cells alone: they
    // are built on the other core while deal.II builds the triangulation
    // (MixedMechanics::prepare_layout; setup() checks the prediction).
    const std::vector<unsigned int> cell_vertices = triangulation_cell_vertices(result.mesh);
    Threads::Task<void>             layout_task   = Threads::new_task(
      [&]() { mechanics->prepare_layout(result.mesh.vertices.size(), cell_vertices); });
    try
      {
        build_triangulation(result.mesh, tria);
      }
    catch (const std::exception &e)
      {
        layout_task.join();
        message = std::string("remeshing produced an invalid mesh: ") + e.what();
        return false;
      }
    layout_task.join();
    particle_tags = result.cloud.boundary_tags;
    const unsigned int n = result.cloud.size();
    // The heat equation's DoFs, layout and matrix depend on the mesh only:
    // they are built on the other core while the mechanics' are (both only
    // read the triangulation; remeshed() touches no data of setup()).
    Threads::Task<void> heat_setup;
    if (thermal->enabled())
      {
        std::vector<double> T(n);
        for (unsigned int v = 0; v < n; ++v)
          T[v] = result.cloud.fields_of(v)[2 * dim + 1];
        heat_setup = Threads::new_task([this, T = std::move(T)]() mutable { thermal->remeshed(std::move(T)); });
      }
    try
      {
        mechanics->setup(tria);
        set_interior_contact();
      }
    catch (...)
      {
        if (heat_setup.joinable())
          heat_setup.join(); // the task uses this object: never leave it running
        throw;
      }
    if (heat_setup.joinable())
      heat_setup.join();
    sub_rebuild.stop();
    TimerOutput::Scope sub_transfer(timer, "remeshing: transfer nodes -> Gauss");
    transfer::interpolate_to_quadrature(tria, mechanics->get_quadrature(), result.cloud, *model,
                                        mechanics->states());
    std::vector<Tensor<1, dim>> du(n);
    std::vector<double>         p(n);
    displacement.assign(n, Tensor<1, dim>());
    for (unsigned int v = 0; v < n; ++v)
      {
        const double *f = result.cloud.fields_of(v);
        for (unsigned int d = 0; d < dim; ++d)
          {
            displacement[v][d] = f[d];
            du[v][d]           = f[dim + d];
          }
        p[v] = f[2 * dim];
      }
    mechanics->set_vertex_fields(du, p);
    if (!thermal->enabled())
      mechanics->set_temperature(nullptr, run_parameters.temperature);
    return true;
  }

  template <int dim>
  void
  Simulator<dim>::set_interior_contact()
  {
    if (contact && contact_parameters.interior_particles)
      mechanics->set_interior_contact_measure(mechanics->mean_face_measure());
  }

  template <int dim>
  void
  Simulator<dim>::undo_remesh()
  {
    TimerOutput::Scope scope(timer, "remeshing");
    const Checkpoint  &c = before_remesh;
    // The cells come back in the order they had: build_triangulation sorts
    // them along the same Morton curve, on which they already lie.
    build_triangulation(c.mesh, tria);
    AssertThrow(tria.n_active_cells() * mechanics->n_q_points() == c.states.size(),
                ExcMessage("undo_remesh: the restored mesh does not match its states"));
    mechanics->setup(tria);
    set_interior_contact();
    mechanics->states() = c.states;
    mechanics->set_vertex_fields(c.increment, c.pressure);
    displacement  = c.displacement;
    particle_tags = c.tags;
    n_bodies      = c.bodies;
    if (thermal->enabled())
      thermal->remeshed(c.temperature);
    else
      mechanics->set_temperature(nullptr, run_parameters.temperature);
    ++remeshes_undone;
  }

  template <int dim>
  void
  Simulator<dim>::log(const std::string &line) const
  {
    if (log_file)
      log_file << line << std::endl;
    if (!run_parameters.quiet)
      std::cout << line << std::endl;
  }

  template <int dim>
  int
  Simulator<dim>::run()
  {
    namespace fs = std::filesystem;
    const fs::path out = run_parameters.output_directory;
    fs::create_directories(out);
    // Snapshots of an earlier run into the same folder would mix with this
    // run's (a longer earlier run leaves its last steps behind, and a script
    // that globs cells-*.csv reads them): remove the files this program
    // writes per step, and its collections, before writing anything.
    // Nothing else in the folder is touched.
    unsigned int stale = 0;
    {
      static const std::regex own(R"((fields|cells|nodes|tool)-[0-9]{5}\.(vtu|csv|h5)|fields\.(pvd|xdmf)|tool\.pvd|forces\.h5)");
      std::vector<fs::path> remove;
      for (const auto &entry : fs::directory_iterator(out))
        if (entry.is_regular_file() && std::regex_match(entry.path().filename().string(), own))
          remove.push_back(entry.path());
      for (const auto &path : remove)
        stale += fs::remove(path);
    }
    {
      std::ofstream p(out / "parameters.prm");
      prm.print_parameters(p, ParameterHandler::PRM);
    }
    log_file.open(out / "log.txt");
    if (stale > 0)
      log("removed " + std::to_string(stale) + " snapshot files of an earlier run from " + out.string());
    statistics_file.open(out / "statistics.csv");
    statistics_file << "step,time,newton_iterations,n_nodes,n_cells";
    for (const unsigned int id : bc.reaction_ids)
      for (unsigned int d = 0; d < dim; ++d)
        statistics_file << ",reaction_" << id << "_" << "xyz"[d];
    statistics_file << ",validation_value\n";
    if (tool)
      {
        forces_file.open(out / "forces.csv");
        forces_file << "step,time,tool_displacement,cutting_force,feed_force,newton_iterations,n_nodes,n_cells,"
                       "dt,max_penetration,active_contact_nodes,max_temperature\n";
        tool_output = std::make_unique<ToolOutput<dim>>(*tool, out.string());
      }

    Timer wall;
    log("pfem_cut: " + std::to_string(dim) + "D, " + std::to_string(tria.n_active_cells()) + " cells, " +
        std::to_string(tria.n_vertices()) + " nodes, " + std::to_string(mechanics->n_dofs()) + " dofs" +
        (remesher ? ", PFEM remeshing every " + std::to_string(remesh_parameters.interval) + " step(s)" : "") +
        (tool ? ", rigid tool" : "") + (thermal->enabled() ? ", thermally coupled" : ", isothermal"));
    if (run_parameters.output_interval > 0)
      write_fields(0);

    const double dt_nominal = run_parameters.time_step;
    const double end_time   = run_parameters.n_steps * dt_nominal;
    const double dt_min     = run_parameters.min_time_step * dt_nominal;
    double       dt         = dt_nominal;
    unsigned int step       = 0;
    bool         remeshed_this_step = false, remesh_undone_this_step = false;
    double       dt_first_try = dt; // Δt of a step's first attempt
    auto fail = [&](const std::string &why) {
      log("ERROR: " + why);
      wall_seconds = wall.wall_time();
      write_summary("failed: " + why);
      return 1;
    };
    while (time < end_time * (1 - 1e-12))
      {
        // PFEM points 1–6, every `Interval` steps (not again on a retry).
        if (remesher && step > 0 && step % remesh_parameters.interval == 0 && !remeshed_this_step)
          {
            std::string message;
            if (!remesh(message))
              return fail("step " + std::to_string(step + 1) + " at t = " + std::to_string(time) + ": " + message);
            remeshed_this_step = true;
            dt_first_try       = dt;
          }

        const double dt_try = std::min(dt, end_time - time);
        NewtonReport report;
        {
          TimerOutput::Scope scope(timer, "mechanics (Newton)");
          report = mechanics->solve_step(time, dt_try, bc, contact.get());
        }
        std::ostringstream line;
        line << "step " << step + 1 << " (" << std::fixed << std::setprecision(1) << 100 * (time + dt_try) / end_time
             << "%)  t=" << std::scientific << std::setprecision(4) << time + dt_try << "  dt=" << std::setprecision(2)
             << dt_try << "  Newton " << report.iterations << ":";
        for (const double r : report.residuals)
          line << " " << std::setprecision(1) << r;
        if (!report.converged)
          {
            log(line.str());
            if (tool && report.worst_vertex >= 0)
              {
                Point<dim> x;
                for (unsigned int d = 0; d < dim; ++d)
                  x[d] = report.worst_position[d];
                std::ostringstream where;
                where << ", tool distance " << std::setprecision(3) << tool->signed_distance(x, time + dt_try);
                report.failure += where.str();
              }
            // A remesh can leave a configuration that no Δt resolves (e.g. a
            // particle inside the tool that the α-shape made interior, so it
            // gets no contact force). After `Retry without remesh after`
            // halvings, the step starts again on the previous mesh, which was
            // in equilibrium, at its first Δt; the next step remeshes as usual.
            if (remeshed_this_step && !remesh_undone_this_step && run_parameters.retry_without_remesh_after > 0 &&
                dt_try <= dt_first_try / std::pow(2.0, run_parameters.retry_without_remesh_after) * (1 + 1e-12))
              {
                undo_remesh();
                remesh_undone_this_step = true;
                ++cut_backs;
                dt = dt_first_try;
                std::ostringstream cut;
                cut << "  cut-back " << cut_backs << ": " << report.failure
                    << "; retrying on the mesh before this step's remesh with dt = " << std::scientific
                    << std::setprecision(3) << dt;
                log(cut.str());
                continue;
              }
            if (dt_try / 2 >= dt_min * (1 - 1e-12))
              {
                ++cut_backs;
                dt = dt_try / 2;
                std::ostringstream cut;
                cut << "  cut-back " << cut_backs << ": " << report.failure << "; retrying with dt = "
                    << std::scientific << std::setprecision(3) << dt;
                log(cut.str());
                continue;
              }
            // The last converged state (after its remesh) is valid data and
            // shows where the run got stuck; the failed iterate is not kept.
            if (run_parameters.output_interval > 0 && step % run_parameters.output_interval != 0)
              {
                write_fields(step);
                log("wrote the last converged state (step " + std::to_string(step) + ") for inspection");
              }
            std::ostringstream msg;
            msg << "step " << step + 1 << " at t = " << time << " failed with dt = " << dt_try
                << " (the minimum): " << report.failure;
            return fail(msg.str());
          }
        mechanics->commit();
        for (unsigned int v = 0; v < displacement.size(); ++v)
          displacement[v] += mechanics->vertex_increment()[v];
        {
          TimerOutput::Scope scope(timer, "thermal");
          const ThermalReport thermal_report = thermal->step(dt_try);
          if (!thermal_report.converged)
            return fail("step " + std::to_string(step + 1) + ": the heat equation did not converge: " +
                        thermal_report.failure);
        }
        time += dt_try;
        last_dt = dt_try;
        ++step;
        ++steps_done;
        remeshed_this_step      = false;
        remesh_undone_this_step = false;
        newton_total += report.iterations;
        line_search_cuts += report.line_search_cuts;
        mispredicted_assemblies += report.extra_assemblies;
        if (report.iterations <= run_parameters.easy_iterations && dt < dt_nominal)
          dt = std::min(2 * dt, dt_nominal);
        const double elapsed = wall.wall_time();
        if (tool)
          line << "  Fc=" << std::setprecision(3) << contact->cutting_force(dim == 2 ? run_parameters.thickness : 1.0)
               << " N";
        line << "  nodes " << tria.n_vertices() << "  ETA " << std::fixed << std::setprecision(0)
             << elapsed / time * (end_time - time) << " s";
        log(line.str());

        TimerOutput::Scope scope(timer, "output");
        statistics_file << step << "," << std::setprecision(10) << std::scientific << time << ","
                        << report.iterations << "," << tria.n_vertices() << "," << tria.n_active_cells();
        for (const unsigned int id : bc.reaction_ids)
          {
            const Tensor<1, dim> r = mechanics->reaction(id) * (dim == 2 ? run_parameters.thickness : 1.0);
            for (unsigned int d = 0; d < dim; ++d)
              statistics_file << "," << r[d];
          }
        statistics_file << "," << validation_value() << "\n";
        if (tool)
          write_force_row(step, report.iterations);
        const bool last = time >= end_time * (1 - 1e-12);
        if (run_parameters.output_interval > 0 && (step % run_parameters.output_interval == 0 || last))
          write_fields(step);
      }
    if (run_parameters.write_hdf5 && tool)
      {
        // The force history as HDF5 datasets too (forces.h5).
        HDF5::File          h5(run_parameters.output_directory + "/forces.h5", HDF5::File::FileAccessMode::create,
                      MPI_COMM_SELF);
        std::vector<double> d, fc, ff;
        for (const auto &f : force_history)
          d.push_back(f[0]), fc.push_back(f[1]), ff.push_back(f[2]);
        h5.write_dataset("tool_displacement", d);
        h5.write_dataset("cutting_force", fc);
        h5.write_dataset("feed_force", ff);
      }
    wall_seconds = wall.wall_time();
    timer.print_summary();
    log(timer_text.str());
    log("mechanics: assembly " + std::to_string(mechanics->assembly_seconds) + " s, linear solve " +
        std::to_string(mechanics->solve_seconds) + " s");
    write_summary("completed");
    log("done: " + std::to_string(steps_done) + " steps, " + std::to_string(newton_total) +
        " Newton iterations, " + std::to_string(cut_backs) + " cut-backs, " + std::to_string(remeshes) +
        " remeshes (" + std::to_string(remeshes_undone) + " undone), " + std::to_string(wall_seconds) + " s");
    return 0;
  }

  template <int dim>
  void
  Simulator<dim>::write_force_row(unsigned int step, unsigned int iterations)
  {
    const double       scale = dim == 2 ? run_parameters.thickness : 1.0;
    const double       travel = tool->velocity().norm() * time;
    const double       fc = contact->cutting_force(scale), ff = contact->feed_force(scale);
    const auto        &rec = contact->record();
    force_history.push_back({travel, fc, ff});
    max_penetration = std::max(max_penetration, rec.max_penetration);
    forces_file << step << "," << std::setprecision(10) << std::scientific << time << "," << travel << "," << fc
                << "," << ff << "," << iterations << "," << tria.n_vertices() << "," << tria.n_active_cells() << ","
                << last_dt << "," << rec.max_penetration << "," << rec.n_active << "," << thermal->max_temperature()
                << std::endl;
  }

  template <int dim>
  double
  Simulator<dim>::validation_value() const
  {
    if (validation.quantity == "point displacement")
      {
        Point<dim> target;
        for (unsigned int d = 0; d < dim; ++d)
          target[d] = validation.point[d];
        // The vertex that started nearest to the point (positions move).
        double       best = 1e300;
        unsigned int best_v = 0;
        const auto  &vertices = tria.get_vertices();
        for (unsigned int v = 0; v < vertices.size(); ++v)
          {
            const double d = (vertices[v] - displacement[v]).distance(target);
            if (d < best)
              best = d, best_v = v;
          }
        return validation.scale * displacement[best_v][validation.component];
      }
    if (validation.quantity == "reaction")
      return validation.scale * mechanics->reaction(validation.boundary_id)[validation.component];
    return 0.0;
  }

  template <int dim>
  double
  Simulator<dim>::pressure_roughness() const
  {
    // RMS of (p_v − mean of its edge neighbours) over RMS of p: ~h·|∇p|/|p|
    // for a smooth field, O(1) for the checkerboard modes of unstable P1/P1.
    const auto         &p = mechanics->vertex_pressure();
    std::vector<double> sum(p.size(), 0.0), count(p.size(), 0.0);
    for (const auto &cell : tria.active_cell_iterators())
      for (const unsigned int a : cell->vertex_indices())
        for (const unsigned int b : cell->vertex_indices())
          if (a != b)
            {
              sum[cell->vertex_index(a)] += p[cell->vertex_index(b)];
              count[cell->vertex_index(a)] += 1;
            }
    double dev2 = 0, p2 = 0;
    for (unsigned int v = 0; v < p.size(); ++v)
      if (count[v] > 0)
        {
          dev2 += std::pow(p[v] - sum[v] / count[v], 2);
          p2 += p[v] * p[v];
        }
    return p2 > 0 ? std::sqrt(dev2 / p2) : 0.0;
  }

  template <int dim>
  void
  Simulator<dim>::write_summary(const std::string &status) const
  {
    std::ofstream s(std::filesystem::path(run_parameters.output_directory) / "summary.json");
    s << std::setprecision(12);
    s << "{\n  \"status\": \"" << status << "\",\n";
    if (validation.quantity != "none")
      {
        const double v = validation_value();
        s << "  \"quantity\": \"" << validation.quantity << "\",\n  \"value\": " << v << ",\n";
        if (validation.has_reference)
          s << "  \"reference\": " << validation.reference << ",\n  \"relative_error\": "
            << std::abs(v - validation.reference) / std::abs(validation.reference) << ",\n";
      }
    s << "  \"pressure_roughness\": " << pressure_roughness() << ",\n";
    s << "  \"time_step_cut_backs\": " << cut_backs << ",\n";
    if (remesher)
      s << "  \"remeshes\": " << remeshes << ",\n  \"remeshes_undone\": " << remeshes_undone
        << ",\n  \"particles_inserted\": " << particles_inserted
        << ",\n  \"particles_inserted_preserving_material\": " << particles_inserted_preserving
        << ",\n  \"particles_removed\": " << particles_removed << ",\n  \"bodies_merged\": " << bodies_merged
        << ",\n  \"max_remesh_measure_change\": "
        << max_remesh_measure_change << ",\n  \"bodies\": " << n_bodies << ",\n";
    if (thermal->enabled())
      s << "  \"max_temperature\": " << thermal->max_temperature() << ",\n"
        << "  \"heat_linear_solves_iterative\": " << thermal->heat_equation()->iterative_solves << ",\n"
        << "  \"heat_linear_solves_direct\": " << thermal->heat_equation()->direct_solves << ",\n";
    if (tool && !force_history.empty())
      {
        // Steady state: mean and standard deviation over the last third of
        // the tool travel.
        const double travel = force_history.back()[0];
        for (const unsigned int k : {1u, 2u})
          {
            double sum = 0, sum2 = 0;
            unsigned int n = 0;
            for (const auto &f : force_history)
              if (f[0] >= 2.0 / 3.0 * travel)
                sum += f[k], sum2 += f[k] * f[k], ++n;
            const double mean = sum / std::max(n, 1u);
            const double sd   = std::sqrt(std::max(sum2 / std::max(n, 1u) - mean * mean, 0.0));
            const char  *name = k == 1 ? "cutting_force" : "feed_force";
            s << "  \"steady_" << name << "_mean\": " << mean << ",\n  \"steady_" << name << "_std\": " << sd
              << ",\n";
          }
        s << "  \"tool_travel\": " << travel << ",\n  \"max_penetration\": " << max_penetration << ",\n";
        // Deformed chip thickness on the final mesh (2D; null if no chip
        // touches the rake face one uncut thickness above the surface).
        const double t_c = chip_thickness(tria, *tool, time, surface_y);
        const double t_u = surface_y - tool->position(time)[1];
        if (std::isfinite(t_c))
          s << "  \"chip_thickness\": " << t_c << ",\n  \"uncut_chip_thickness\": " << t_u
            << ",\n  \"chip_compression_ratio\": " << t_c / t_u << ",\n";
        else
          s << "  \"chip_thickness\": null,\n  \"uncut_chip_thickness\": " << t_u << ",\n";
      }
    {
      const auto phases = timer.get_summary_data(TimerOutput::total_wall_time);
      s << "  \"phase_seconds\": {";
      for (const auto &[name, seconds] : phases)
        s << "\"" << name << "\": " << seconds << ", ";
      s << "\"assembly\": " << mechanics->assembly_seconds << ", \"linear solve\": " << mechanics->solve_seconds
        << ", \"contact\": " << mechanics->contact_seconds << ", \"Delaunay\": " << remesh_seconds[0]
        << ", \"alpha-shape and quality\": " << remesh_seconds[1] << ", \"refinement and bodies\": " << remesh_seconds[2]
        << "},\n";
    }
    s << "  \"steps\": " << steps_done << ",\n  \"newton_iterations_total\": " << newton_total
      << ",\n  \"line_search_cuts_total\": " << line_search_cuts
      << ",\n  \"residual_only_assemblies_repeated\": " << mispredicted_assemblies
      << ",\n  \"layout_predictions_used\": " << mechanics->layout_predictions_used
      << ",\n  \"layout_predictions_failed\": " << mechanics->layout_predictions_failed
      << ",\n  \"wall_seconds\": " << wall_seconds << ",\n  \"n_nodes\": " << tria.n_vertices()
      << ",\n  \"n_cells\": " << tria.n_active_cells() << ",\n  \"n_dofs\": " << mechanics->n_dofs() << "\n}\n";
  }

  template <int dim>
  void
  Simulator<dim>::write_fields(unsigned int step) const
  {
    if (!run_parameters.write_vtu && !run_parameters.write_csv && !run_parameters.write_hdf5 && !tool_output)
      return;
    // Cell fields: averages over the quadrature points.
    const unsigned int nq = mechanics->n_q_points();
    const auto        &states = mechanics->states();
    dealii::Vector<float> xi(tria.n_active_cells()), xi_rate(tria.n_active_cells()),
      von_mises(tria.n_active_cells());
    for (unsigned int c = 0; c < tria.n_active_cells(); ++c)
      for (unsigned int q = 0; q < nq; ++q)
        {
          const MaterialState &s = states[c * nq + q];
          xi(c) += s.xi / nq;
          xi_rate(c) += s.xi_rate / nq;
          // von Mises of the Cauchy stress: √(3/2)|s|/J, s the model's deviatoric Kirchhoff stress.
          von_mises(c) += std::sqrt(1.5) * model->deviatoric_stress(s).norm() / s.J / nq;
        }
    // Nodal fields through the vertex→dof table.
    const auto            &dh = mechanics->get_dof_handler();
    dealii::Vector<double> nodal(dh.n_dofs());
    const auto            &vd = mechanics->vertex_dofs();
    for (unsigned int v = 0; v < vd.size(); ++v)
      {
        for (unsigned int d = 0; d < dim; ++d)
          nodal(vd[v][d]) = displacement[v][d];
        nodal(vd[v][dim]) = mechanics->vertex_pressure()[v];
      }
    std::vector<std::string> names(dim, "displacement");
    names.push_back("kirchhoff_pressure");
    std::vector<DataComponentInterpretation::DataComponentInterpretation> interp(
      dim, DataComponentInterpretation::component_is_part_of_vector);
    interp.push_back(DataComponentInterpretation::component_is_scalar);

    DataOut<dim> data_out;
    data_out.attach_dof_handler(dh);
    data_out.add_data_vector(nodal, names, DataOut<dim>::type_dof_data, interp);
    data_out.add_data_vector(xi, "equivalent_plastic_strain");
    data_out.add_data_vector(xi_rate, "equivalent_plastic_strain_rate");
    data_out.add_data_vector(von_mises, "von_mises");
    // Nodal velocity Δu/Δt and the boundary flag of the particles.
    dealii::Vector<double> velocity(dh.n_dofs());
    for (unsigned int v = 0; v < vd.size(); ++v)
      {
        for (unsigned int d = 0; d < dim; ++d)
          velocity(vd[v][d]) = last_dt > 0 ? mechanics->vertex_increment()[v][d] / last_dt : 0.0;
        velocity(vd[v][dim]) = mechanics->vertex_boundary_measure()[v] > 0 ? 1.0 : 0.0;
      }
    std::vector<std::string> vnames(dim, "velocity");
    vnames.push_back("boundary_particle");
    data_out.add_data_vector(velocity, vnames, DataOut<dim>::type_dof_data, interp);
    thermal->add_output(data_out);
    data_out.build_patches(mechanics->get_mapping(), 1);

    std::ostringstream name;
    name << "fields-" << std::setw(5) << std::setfill('0') << step << ".vtu";
    if (run_parameters.write_vtu)
      {
        std::ofstream f(std::filesystem::path(run_parameters.output_directory) / name.str());
        data_out.write_vtu(f);
      }
    if (run_parameters.write_hdf5)
      {
        // HDF5 heavy data + one XDMF index that ParaView opens as a series.
        const std::string h5 = "fields-" + name.str().substr(7, 5) + ".h5";
        const std::string dir = run_parameters.output_directory;
        DataOutBase::DataOutFilter filter(DataOutBase::DataOutFilterFlags(true, true));
        data_out.write_filtered_data(filter);
        data_out.write_hdf5_parallel(filter, dir + "/" + h5, MPI_COMM_SELF);
        xdmf_entries.push_back(data_out.create_xdmf_entry(filter, h5, time, MPI_COMM_SELF));
        data_out.write_xdmf_file(xdmf_entries, dir + "/fields.xdmf", MPI_COMM_SELF);
      }
    pvd_records.emplace_back(time, name.str());
    if (tool_output)
      {
        tool_output->write(step, time);
        std::ostringstream tname;
        tname << "tool-" << std::setw(5) << std::setfill('0') << step << ".csv";
        std::ofstream t(std::filesystem::path(run_parameters.output_directory) / tname.str());
        t << "x,y\n" << std::setprecision(9);
        for (const auto &x : tool->outline(time))
          t << x[0] << "," << x[1] << "\n";
      }
    if (run_parameters.write_csv)
      {
        // Plain-text snapshot for contrib/plot_field.py: nodes, then cells.
        std::ostringstream base;
        base << std::setw(5) << std::setfill('0') << step;
        std::ofstream nodes(std::filesystem::path(run_parameters.output_directory) / ("nodes-" + base.str() + ".csv"));
        nodes << (dim == 2 ? "x,y,ux,uy" : "x,y,z,ux,uy,uz") << ",pressure,boundary"
              << (thermal->enabled() ? ",temperature" : "") << "\n"
              << std::setprecision(9);
        const auto &vertices = tria.get_vertices();
        for (unsigned int v = 0; v < vertices.size(); ++v)
          {
            for (unsigned int d = 0; d < dim; ++d)
              nodes << vertices[v][d] << ",";
            for (unsigned int d = 0; d < dim; ++d)
              nodes << displacement[v][d] << ",";
            nodes << mechanics->vertex_pressure()[v] << "," << (mechanics->vertex_boundary_measure()[v] > 0);
            if (thermal->enabled())
              nodes << "," << thermal->vertex_temperature()[v];
            nodes << "\n";
          }
        std::ofstream cells(std::filesystem::path(run_parameters.output_directory) / ("cells-" + base.str() + ".csv"));
        cells << (dim == 2 ? "v0,v1,v2" : "v0,v1,v2,v3")
              << ",equivalent_plastic_strain,equivalent_plastic_strain_rate,von_mises\n";
        for (const auto &cell : tria.active_cell_iterators())
          {
            for (const unsigned int v : cell->vertex_indices())
              cells << cell->vertex_index(v) << ",";
            const unsigned int c = cell->active_cell_index();
            cells << xi(c) << "," << xi_rate(c) << "," << von_mises(c) << "\n";
          }
      }
    std::ofstream pvd(std::filesystem::path(run_parameters.output_directory) / "fields.pvd");
    DataOutBase::write_pvd_record(pvd, pvd_records);
  }

  template class Simulator<2>;
  template class Simulator<3>;

  int
  run_scene(ParameterHandler &prm)
  {
    const unsigned int dim = prm.get_integer("Dimension");
    if (dim == 2)
      return Simulator<2>(prm).run();
    return Simulator<3>(prm).run();
  }
} // namespace pfem_cut
