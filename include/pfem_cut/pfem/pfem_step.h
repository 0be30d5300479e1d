#pragma once

#include <deal.II/base/timer.h>
#include <deal.II/grid/tria.h>

#include <pfem_cut/constitutive/material_state.h>
#include <pfem_cut/geometry/simplex_mesh.h>
#include <pfem_cut/mechanics/mixed_mechanics.h>
#include <pfem_cut/pfem/particle_cloud.h>
#include <pfem_cut/pfem/particle_fields.h>
#include <pfem_cut/pfem/remesher.h>

#include <array>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace pfem_cut
{
  /// What the remeshes of a run did, summed (summary.json).
  struct PfemStatistics
  {
    unsigned int remeshes = 0, remeshes_undone = 0;
    unsigned int particles_inserted = 0, particles_removed = 0;
    /// Of particles_inserted: put into grown material (Remeshing/Preserve material).
    unsigned int particles_inserted_preserving = 0;
    unsigned int bodies_merged = 0; ///< RemeshReport::bodies_merged
    double       max_measure_change = 0;
    /// Sum of the relative area/volume changes of the remeshes: the part of
    /// the drift of the body's measure that the remeshes make (the rest is
    /// the solves').
    double measure_change_sum = 0;
    /// The remesher's sub-phases [s]: Delaunay, α-shape + quality control,
    /// the rest (refinement, bodies, output mesh).
    std::array<double, 3> seconds{};
  };

  /**
   * The PFEM mesh regeneration of a time step (Section 3, points 1–7):
   *  1. smoothing of the Gauss-point states to the nodes,
   *  2–3. the particle cloud: positions, boundary tags and every nodal field
   *     the physics register (ParticleFieldCarrier), by name,
   *  4–5. Delaunay, α-shape, quality control and refinement (Remesher),
   *  6. the new triangulation and the physics' DoFs,
   *  7. interpolation nodes → Gauss points and the nodal fields back.
   *
   * With `keep_state_before_remesh`, remesh() keeps the converged state of
   * the previous step on its own mesh, and undo() puts it back (Time/Retry
   * without remesh after).
   */
  template <int dim>
  class PfemStep
  {
  public:
    PfemStep(const RemeshParameters    &parameters,
             Triangulation<dim>         &tria,
             MixedMechanics<dim>        &mechanics,
             std::vector<std::uint64_t> initial_boundary_tags,
             bool                        keep_state_before_remesh,
             TimerOutput                &timer);

    /// Registers a physics' nodal fields; the particles carry them in the
    /// order of registration.
    void add_fields(ParticleFieldCarrier<dim> &carrier);
    /// Called after the mechanics have set up their DoFs on a new mesh
    /// (remesh() and undo()), before the fields come back.
    void set_new_mesh_hook(std::function<void()> hook) { new_mesh_hook = std::move(hook); }
    /// The rigid obstacle of the α-shape (Remesher::set_obstacle).
    void set_obstacle(std::function<double(const Point<dim> &)> signed_distance);
    /// The local minimum element size (Remesher::set_minimum_element_size).
    void set_minimum_element_size(std::function<double(const Point<dim> &)> size);
    /// The vertex pairs of a new mesh that the mechanics' matrix couples
    /// beyond its cells (MixedMechanics::set_vertex_couplings).
    void set_vertex_couplings(
      std::function<std::vector<std::array<unsigned int, 2>>(const SimplexMesh<dim> &)> pairs_of_mesh);
    /// A remesh that fails writes its input cloud to `path`
    /// (write_particle_cloud) with the measure and body count before it and
    /// the lines `context()` returns (e.g. the time), so that the failure can
    /// be replayed by the remesher alone. Empty path: nothing is written.
    void set_failure_dump(std::string path, std::function<std::map<std::string, std::string>()> context);

    /// Whether step `step` (0-based, about to start) remeshes first.
    bool due(unsigned int step) const { return step > 0 && step % interval == 0; }
    /// Points 1–7; returns false with `message` on failure.
    bool remesh(std::string &message);
    /// Puts back the mesh and every field as they were before the last
    /// remesh (the converged state of the previous step).
    void undo();

    const PfemStatistics &statistics() const { return stats; }
    /// The particles' boundary-tag masks (vertex k of the current mesh).
    const std::vector<std::uint64_t> &particle_boundary_tags() const { return boundary_tags; }
    /// The state of a checkpoint: tags, bodies and the statistics so far,
    /// for the mesh the caller has rebuilt.
    void restore(std::vector<std::uint64_t> tags, unsigned int n_bodies, const PfemStatistics &statistics)
    {
      boundary_tags = std::move(tags);
      bodies        = n_bodies;
      stats         = statistics;
    }
    unsigned int          n_bodies() const { return bodies; }
    unsigned int          interval_steps() const { return interval; }

  private:
    /// Points 2–3 without the smoothing: the particles of the current mesh
    /// with the registered fields.
    ParticleCloud<dim> particles_of_current_mesh() const;
    /// The state undo() restores.
    void save_state_before_remesh(const ParticleCloud<dim> &particles);
    void record(const RemeshReport &report);
    void dump_failed_input(const ParticleCloud<dim> &cloud, double measure) const;
    /// Point 6; false with `message` if deal.II rejects the mesh.
    bool rebuild(const RemeshResult<dim> &result, std::string &message);
    bool build_mesh(const SimplexMesh<dim> &mesh, std::string &message);
    /// The mechanics' DoFs on the new mesh, while the carriers that may do
    /// so unpack on another core.
    void set_up_physics(const ParticleCloud<dim> &particles);
    /// Point 7: nodes → Gauss points, and the remaining nodal fields.
    void transfer_to_new_mesh(const ParticleCloud<dim> &particles);

    const unsigned int                       interval;
    const RemeshParameters::StateTransfer    state_transfer;
    Triangulation<dim>                      &tria;
    MixedMechanics<dim>                     &mechanics;
    Remesher<dim>                            remesher;
    TimerOutput                             &timer;
    std::vector<ParticleFieldCarrier<dim> *> carriers;
    std::function<void()>                    new_mesh_hook;
    std::function<std::vector<std::array<unsigned int, 2>>(const SimplexMesh<dim> &)> vertex_couplings;
    std::string                              failure_dump_path;
    std::function<std::map<std::string, std::string>()> failure_context;

    /// Boundary-tag masks of the particles (the initial geometry's ids).
    std::vector<std::uint64_t> boundary_tags;
    unsigned int               bodies = 1;
    PfemStatistics             stats;

    /// The converged state of the previous step on its own mesh.
    struct StateBeforeRemesh
    {
      SimplexMesh<dim>           mesh;
      std::vector<MaterialState> states;
      ParticleCloud<dim>         particles; ///< registered fields and tags
      unsigned int               bodies = 1;
    };
    std::unique_ptr<StateBeforeRemesh> before_remesh;
  };

  /// The mesh of `tria` as vertices, cells and boundary faces with their ids.
  template <int dim>
  SimplexMesh<dim> simplex_mesh_of(const Triangulation<dim> &tria);
} // namespace pfem_cut
