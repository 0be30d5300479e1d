#include <pfem_cut/pfem/pfem_step.h>
#include <pfem_cut/pfem/particle_cloud_io.h>
#include <pfem_cut/pfem/transfer.h>

#include <deal.II/base/thread_management.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

namespace pfem_cut
{
  template <int dim>
  SimplexMesh<dim>
  simplex_mesh_of(const Triangulation<dim> &tria)
  {
    SimplexMesh<dim> mesh;
    mesh.vertices = tria.get_vertices();
    for (const auto &cell : tria.active_cell_iterators())
      {
        std::array<unsigned int, dim + 1> v;
        for (unsigned int k = 0; k <= dim; ++k)
          v[k] = cell->vertex_index(k);
        mesh.cells.push_back(v);
        for (const unsigned int f : cell->face_indices())
          if (cell->face(f)->at_boundary())
            {
              typename SimplexMesh<dim>::BoundaryFace face;
              for (unsigned int k = 0; k < dim; ++k)
                face.vertices[k] = cell->face(f)->vertex_index(k);
              face.id = cell->face(f)->boundary_id();
              mesh.boundary_faces.push_back(face);
            }
      }
    return mesh;
  }

  template <int dim>
  PfemStep<dim>::PfemStep(const RemeshParameters    &parameters,
                          Triangulation<dim>         &tria,
                          MixedMechanics<dim>        &mechanics,
                          std::vector<std::uint64_t> initial_boundary_tags,
                          bool                        keep_state_before_remesh,
                          TimerOutput                &timer)
    : interval(parameters.interval)
    , state_transfer(parameters.state_transfer)
    , tria(tria)
    , mechanics(mechanics)
    , remesher(parameters)
    , timer(timer)
    , boundary_tags(std::move(initial_boundary_tags))
  {
    if (keep_state_before_remesh)
      before_remesh = std::make_unique<StateBeforeRemesh>();
  }

  template <int dim>
  void
  PfemStep<dim>::add_fields(ParticleFieldCarrier<dim> &carrier)
  {
    carriers.push_back(&carrier);
  }

  template <int dim>
  void
  PfemStep<dim>::set_obstacle(std::function<double(const Point<dim> &)> signed_distance)
  {
    remesher.set_obstacle(std::move(signed_distance));
  }

  template <int dim>
  void
  PfemStep<dim>::set_minimum_element_size(std::function<double(const Point<dim> &)> size)
  {
    remesher.set_minimum_element_size(std::move(size));
  }

  template <int dim>
  void
  PfemStep<dim>::set_vertex_couplings(
    std::function<std::vector<std::array<unsigned int, 2>>(const SimplexMesh<dim> &)> pairs_of_mesh)
  {
    vertex_couplings = std::move(pairs_of_mesh);
  }

  template <int dim>
  void
  PfemStep<dim>::set_failure_dump(std::string path, std::function<std::map<std::string, std::string>()> context)
  {
    failure_dump_path = std::move(path);
    failure_context   = std::move(context);
  }

  template <int dim>
  void
  PfemStep<dim>::dump_failed_input(const ParticleCloud<dim> &cloud, double measure) const
  {
    if (failure_dump_path.empty())
      return;
    std::map<std::string, std::string> context = failure_context ? failure_context() : decltype(context)();
    std::ostringstream                 m;
    m << std::setprecision(17) << measure;
    context["measure before"] = m.str();
    context["bodies before"]  = std::to_string(bodies);
    write_particle_cloud(failure_dump_path, cloud, context);
  }

  template <int dim>
  ParticleCloud<dim>
  PfemStep<dim>::particles_of_current_mesh() const
  {
    ParticleCloud<dim> cloud(carried_field_names(carriers));
    cloud.resize(tria.n_vertices());
    cloud.positions     = tria.get_vertices();
    cloud.boundary_tags = boundary_tags;
    for (const auto *carrier : carriers)
      carrier->pack(cloud);
    // The current cells, if a rule of the remesher compares with them
    // (Keep gaps open, Keep material at obstacle, Preserve material).
    if (remesher.uses_previous_cells())
      {
        cloud.previous_cells.reserve(tria.n_active_cells() * (dim + 1));
        for (const auto &cell : tria.active_cell_iterators())
          for (const unsigned int v : cell->vertex_indices())
            cloud.previous_cells.push_back(cell->vertex_index(v));
      }
    return cloud;
  }

  template <int dim>
  void
  PfemStep<dim>::save_state_before_remesh(const ParticleCloud<dim> &particles)
  {
    StateBeforeRemesh &s = *before_remesh;
    s.mesh               = simplex_mesh_of(tria);
    s.states             = mechanics.states();
    s.particles          = particles;
    s.particles.previous_cells.clear();
    s.bodies = bodies;
  }

  template <int dim>
  bool
  PfemStep<dim>::remesh(std::string &message)
  {
    TimerOutput::Scope scope(timer, "remeshing");
    // Points 1–3: smoothing Gauss → nodes; the particles carry everything.
    ParticleCloud<dim> cloud = particles_of_current_mesh();
    if (before_remesh)
      save_state_before_remesh(cloud);
    {
      // Divided among the ranks by vertex: each fits those it owns.
      TimerOutput::Scope   sub(timer, "remeshing: smoothing Gauss -> nodes");
      const auto           method    = transfer::Smoothing::volume_weighted_linear_fit;
      const CellPartition *partition = &mechanics.cell_partition();
      if (state_transfer == RemeshParameters::StateTransfer::increment)
        transfer::smooth_increment_to_vertices(tria, mechanics.get_quadrature(), mechanics.states(),
                                               mechanics.constitutive_model(), cloud, method, partition);
      else
        transfer::smooth_to_vertices(tria, mechanics.get_quadrature(), mechanics.states(),
                                     mechanics.constitutive_model(), cloud, method, partition);
    }

    // Points 4–5: Delaunay, α-shape, quality control, refinement.
    const double measure = triangulation_measure(tria);
    TimerOutput::Scope      sub_remesh(timer, "remeshing: Delaunay + alpha-shape + quality + refinement");
    const RemeshResult<dim> result =
      remesher.remesh(cloud, measure, bodies, transfer::plastic_power_field(cloud));
    sub_remesh.stop();
    record(result.report);
    if (!result.report.success)
      {
        dump_failed_input(cloud, measure);
        message = "remeshing failed: " + result.report.message;
        return false;
      }
    bodies = result.report.bodies;

    // Points 6–7: the new triangulation, DoFs, and nodes → Gauss.
    if (!rebuild(result, message))
      return false;
    transfer_to_new_mesh(result.cloud);
    return true;
  }

  template <int dim>
  void
  PfemStep<dim>::record(const RemeshReport &report)
  {
    stats.seconds[0] += report.seconds_delaunay;
    stats.seconds[1] += report.seconds_alpha;
    stats.seconds[2] += report.seconds_total - report.seconds_delaunay - report.seconds_alpha;
    if (!report.success)
      return;
    ++stats.remeshes;
    stats.particles_inserted += report.inserted;
    stats.particles_inserted_preserving += report.inserted_preserving;
    stats.bodies_merged += report.bodies_merged;
    stats.particles_removed += report.particles_in + report.inserted - report.particles_out;
    stats.max_measure_change = std::max(stats.max_measure_change, std::abs(report.relative_change));
    stats.measure_change_sum += report.relative_change;
  }

  template <int dim>
  bool
  PfemStep<dim>::rebuild(const RemeshResult<dim> &result, std::string &message)
  {
    TimerOutput::Scope sub_rebuild(timer, "remeshing: rebuild mesh + DoFs + matrix");
    if (!build_mesh(result.mesh, message))
      return false;
    boundary_tags = result.cloud.boundary_tags;
    mechanics.set_vertex_tags(boundary_tags);
    set_up_physics(result.cloud);
    return true;
  }

  template <int dim>
  bool
  PfemStep<dim>::build_mesh(const SimplexMesh<dim> &mesh, std::string &message)
  {
    // The mechanics' CSR layout and matrix follow from the cells alone: they
    // are built on the other core while deal.II builds the triangulation
    // (MixedMechanics::prepare_layout; setup() checks the prediction).
    const std::vector<unsigned int> cell_vertices = triangulation_cell_vertices(mesh);
    if (vertex_couplings)
      mechanics.set_vertex_couplings(vertex_couplings(mesh));
    Threads::Task<void>             layout_task   = Threads::new_task(
      [&]() { mechanics.prepare_layout(mesh.vertices.size(), cell_vertices); });
    try
      {
        build_triangulation(mesh, tria);
      }
    catch (const std::exception &e)
      {
        layout_task.join();
        message = std::string("remeshing produced an invalid mesh: ") + e.what();
        return false;
      }
    layout_task.join();
    return true;
  }

  template <int dim>
  void
  PfemStep<dim>::set_up_physics(const ParticleCloud<dim> &particles)
  {
    // E.g. the heat equation's DoFs, layout and matrix depend on the mesh
    // only: they are built on the other core while the mechanics' are (both
    // only read the triangulation).
    std::vector<Threads::Task<void>> concurrent;
    for (auto *carrier : carriers)
      if (carrier->unpacks_concurrently())
        concurrent.push_back(Threads::new_task([carrier, &particles]() { carrier->unpack(particles); }));
    const auto join_all = [&concurrent]() {
      for (auto &task : concurrent)
        if (task.joinable())
          task.join();
    };
    try
      {
        mechanics.setup(tria);
        if (new_mesh_hook)
          new_mesh_hook();
      }
    catch (...)
      {
        join_all(); // the tasks use these objects: never leave them running
        throw;
      }
    join_all();
  }

  template <int dim>
  void
  PfemStep<dim>::transfer_to_new_mesh(const ParticleCloud<dim> &particles)
  {
    TimerOutput::Scope sub_transfer(timer, "remeshing: transfer nodes -> Gauss");
    transfer::interpolate_to_quadrature(tria, mechanics.get_quadrature(), particles, mechanics.constitutive_model(),
                                        mechanics.states());
    for (auto *carrier : carriers)
      if (!carrier->unpacks_concurrently())
        carrier->unpack(particles);
  }

  template <int dim>
  void
  PfemStep<dim>::undo()
  {
    TimerOutput::Scope       scope(timer, "remeshing");
    const StateBeforeRemesh &s = *before_remesh;
    // The cells come back in the order they had: build_triangulation sorts
    // them along the same Morton curve, on which they already lie.
    build_triangulation(s.mesh, tria);
    AssertThrow(tria.n_active_cells() * mechanics.n_q_points() == s.states.size(),
                ExcMessage("PfemStep::undo: the restored mesh does not match its states"));
    mechanics.set_vertex_tags(s.particles.boundary_tags);
    mechanics.setup(tria);
    if (new_mesh_hook)
      new_mesh_hook();
    mechanics.states() = s.states;
    for (auto *carrier : carriers)
      carrier->unpack(s.particles);
    boundary_tags = s.particles.boundary_tags;
    bodies        = s.bodies;
    ++stats.remeshes_undone;
  }

  template SimplexMesh<2> simplex_mesh_of(const Triangulation<2> &);
  template SimplexMesh<3> simplex_mesh_of(const Triangulation<3> &);
  template class PfemStep<2>;
  template class PfemStep<3>;
} // namespace pfem_cut
