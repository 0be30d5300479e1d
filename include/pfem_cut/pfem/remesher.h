#pragma once

#include <pfem_cut/geometry/simplex_mesh.h>
#include <pfem_cut/pfem/particle_cloud.h>
#include <pfem_cut/pfem/remesh_parameters.h>

#include <functional>
#include <string>
#include <vector>

namespace pfem_cut
{
  using namespace dealii;

  template <int dim>
  struct RemeshResult
  {
    /// The new particles: survivors in their old order, then inserted ones.
    ParticleCloud<dim> cloud;
    /// Vertices = cloud.positions, positively oriented cells, boundary faces
    /// with ids from the tags (face_boundary_id()).
    SimplexMesh<dim> mesh;
    /// For each new particle, its index in the input cloud, or
    /// numbers::invalid_unsigned_int if it was inserted.
    std::vector<unsigned int> source;
    /// Body (connected component through faces) of each cell, 0-based.
    std::vector<unsigned int> cell_body;
    RemeshReport report;
  };

  /**
   * The mesh regeneration of the PFEM (Section 3, points 3–4, Sections 3.1
   * and 3.2): Delaunay triangulation of the particles (CGAL, Epick kernel,
   * vertex info = particle id), α-shape, quality control by node removal,
   * refinement by plastic power, connected components. It knows nothing about
   * mechanics beyond the nodal fields it carries: new particles get every
   * field by linear interpolation in the simplex they were inserted in.
   *
   * Deterministic: the same cloud gives a bit-identical result (CGAL's range
   * insertion sorts spatially with a fixed-seed shuffle; every loop here runs
   * in index order).
   */
  template <int dim>
  class Remesher
  {
  public:
    explicit Remesher(const RemeshParameters &parameters);

    /**
     * Makes a mesh of `cloud`. `measure_before` is the area/volume of the
     * mesh the particles come from (≤ 0: no measure check);
     * `bodies_before` its number of bodies (0: no check);
     * `plastic_power_field` the nodal field with the plastic power density
     * σ_y ξ̇ [W/m³] used for refinement (invalid_unsigned_int: none).
     */
    RemeshResult<dim> remesh(const ParticleCloud<dim> &cloud,
                             double                    measure_before,
                             unsigned int              bodies_before       = 0,
                             unsigned int              plastic_power_field = numbers::invalid_unsigned_int) const;

    /**
     * A rigid obstacle the material cannot enter, as a signed distance
     * (negative inside), e.g. the tool at the time of the remesh. A Delaunay
     * simplex whose centroid or an edge midpoint lies deeper than
     * `obstacle_depth_factor` × h inside it is removed whatever its size:
     * without this, a chord between two contact particles on a curved tool
     * edge, and the flat "cap" below it, pass the α test, and the particles
     * under the cap count as interior and get no contact force.
     * An empty function (the default) means no obstacle.
     */
    void set_obstacle(std::function<double(const Point<dim> &)> signed_distance)
    {
      obstacle = std::move(signed_distance);
    }

    /**
     * The local minimum element size [m] of the refinement and the floor of
     * h in the short-edge test, as a function of position, e.g. finer at a
     * sharp tool edge (RemeshParameters::tool_edge_size_factor). An empty
     * function (the default) means Minimum element size everywhere.
     */
    void set_minimum_element_size(std::function<double(const Point<dim> &)> size)
    {
      minimum_element_size = std::move(size);
    }

    /// Whether remesh() uses ParticleCloud::previous_cells (a rule that
    /// compares with the previous mesh is on): the caller need not collect
    /// them otherwise.
    bool uses_previous_cells() const { return parameters.uses_previous_cells(); }

  private:
    RemeshParameters                           parameters;
    std::function<double(const Point<dim> &)> obstacle;
    std::function<double(const Point<dim> &)> minimum_element_size;
  };

  /// Number of bodies (connected components through shared faces) of a mesh.
  template <int dim>
  unsigned int count_bodies(const SimplexMesh<dim> &mesh);
} // namespace pfem_cut
