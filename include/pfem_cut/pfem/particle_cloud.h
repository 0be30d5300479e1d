#pragma once

#include <deal.II/base/point.h>
#include <deal.II/grid/tria.h>

#include <pfem_cut/geometry/simplex_mesh.h>

#include <cstdint>
#include <string>
#include <vector>

namespace pfem_cut
{
  using namespace dealii;

  /**
   * The particles of the PFEM (Section 3, points 2–3): once the smoothing has
   * moved every variable to the nodes, the connectivity is dropped and all
   * that is left is this cloud. Particle k is vertex k of the mesh it came
   * from and of the mesh the remesher makes of it.
   *
   * Besides the position, each particle carries
   *  - a boundary-tag mask: bit b set means the particle lay on boundary id b
   *    of the *initial* geometry (ids 0..63). After remeshing, a boundary face
   *    gets the lowest bit its vertices have in common, so that Dirichlet
   *    ids survive the re-triangulation (Section 3.1: the boundary particles
   *    change at every remesh, the rules that apply to them do not);
   *  - n_fields() named nodal values, stored flat (particle-major): the
   *    displacement, velocity, pressure, temperature and the smoothed
   *    internal variables, whatever the time loop registers.
   */
  template <int dim>
  class ParticleCloud
  {
  public:
    ParticleCloud() = default;
    explicit ParticleCloud(const std::vector<std::string> &field_names);

    unsigned int size() const { return positions.size(); }
    unsigned int n_fields() const { return names.size(); }
    const std::vector<std::string> &field_names() const { return names; }

    /// Index of the named field; throws if there is none.
    unsigned int field_index(const std::string &name) const;
    /// Index of the named field, or numbers::invalid_unsigned_int.
    unsigned int find_field(const std::string &name) const;
    /// Appends a field (value 0 on every particle) unless it exists;
    /// returns its index.
    unsigned int add_field(const std::string &name);

    /// Resizes to n particles (new ones at the origin, tag 0, fields 0).
    void resize(unsigned int n);
    /// Appends one particle; `values` must hold n_fields() numbers (or be
    /// nullptr for zeros). Returns its index.
    unsigned int add_particle(const Point<dim> &x, std::uint64_t tags, const double *values = nullptr);

    double &field(unsigned int particle, unsigned int f) { return values[particle * names.size() + f]; }
    double field(unsigned int particle, unsigned int f) const { return values[particle * names.size() + f]; }
    /// Pointer to the n_fields() values of one particle.
    double *fields_of(unsigned int particle) { return values.data() + particle * names.size(); }
    const double *fields_of(unsigned int particle) const { return values.data() + particle * names.size(); }

    /// Copies field f into / out of a per-particle vector.
    std::vector<double> get_field(unsigned int f) const;
    void set_field(unsigned int f, const std::vector<double> &v);

    /// Positions (index = particle = mesh vertex).
    std::vector<Point<dim>> positions;
    /// Boundary-tag masks of the initial geometry, see the class comment.
    std::vector<std::uint64_t> boundary_tags;
    /// Flat nodal values, values[p * n_fields() + f].
    std::vector<double> values;
    /// Optional: the cells of the mesh the particles come from, dim+1
    /// particle indices each, flattened. Lets the remesher tell material
    /// that grew from a gap (RemeshParameters::preserve_material). Empty =
    /// unknown.
    std::vector<unsigned int> previous_cells;

  private:
    std::vector<std::string> names;
  };

  /// Tag masks from the boundary faces of `mesh`: every vertex of a face with
  /// id b < 64 gets bit b. Faces with id >= 64 set no bit.
  template <int dim>
  std::vector<std::uint64_t> boundary_tags_of(const SimplexMesh<dim> &mesh);

  /// A cloud with the vertices of `mesh` as particles, tags from its boundary
  /// faces, and the given (zero) fields.
  template <int dim>
  ParticleCloud<dim> make_particle_cloud(const SimplexMesh<dim> &mesh,
                                         const std::vector<std::string> &field_names = {});

  /// Moves the particles to the vertices of `tria` (after commit() has moved
  /// the mesh to x_{n+1}). The vertex count must match.
  template <int dim>
  void update_positions(ParticleCloud<dim> &cloud, const Triangulation<dim> &tria);

  /// Boundary id of a face whose vertices have the given tag masks: the
  /// lowest bit they share, else `free_surface_id` (Section 3.1).
  inline types::boundary_id
  face_boundary_id(std::uint64_t common_tags, types::boundary_id free_surface_id)
  {
    return common_tags == 0 ? free_surface_id : types::boundary_id(__builtin_ctzll(common_tags));
  }
} // namespace pfem_cut
