#pragma once
// The mesh the particles come from (ParticleCloud::previous_cells), as a
// point-location structure: which simplices of a new triangulation lie in
// material that was there and which in a gap (material_preservation,
// gap_rule). Internal to the remesher.

#include <pfem_cut/pfem/particle_cloud.h>

#include <array>
#include <vector>

namespace pfem_cut::remeshing
{
  template <int dim>
  class PreviousMesh
  {
  public:
    /// The cells of `input.previous_cells` on the positions of `input`.
    explicit PreviousMesh(const ParticleCloud<dim> &input);

    bool empty() const { return n_cells == 0; }
    /// Whether p lies in a previous cell (within a relative 1e-12).
    bool contains(const Point<dim> &p) const;
    /// Whether the simplex with these particle indices is a previous cell.
    bool has_cell(std::array<unsigned int, dim + 1> vertices) const;

  private:
    /// A uniform grid of buckets over the cells' bounding box, each
    /// listing the cells whose bounding box overlaps it: a query tests the
    /// few cells of one bucket.
    void make_buckets();
    unsigned int bucket_of(const Point<dim> &p) const;

    const std::vector<Point<dim>>   &x;
    const std::vector<unsigned int> &cells;
    const unsigned int               n_cells;
    Point<dim>                       lower;
    double                           bucket_size = 1;
    std::array<unsigned int, dim>    n_buckets;
    std::vector<unsigned int>        bucket_start, bucket_cells;
    std::vector<std::array<unsigned int, dim + 1>> sorted_cells;
  };
} // namespace pfem_cut::remeshing
