#pragma once
// Delaunay triangulation of the particles (Section 3, point 4), behind a
// small interface so that CGAL stays in source/pfem/delaunay.cc.

#include <deal.II/base/point.h>

#include <array>
#include <memory>
#include <vector>

namespace pfem_cut::remeshing
{
  using namespace dealii;

  /// CGAL's Delaunay triangulation (Epick kernel, vertex info = particle
  /// index) for dim = 2, 3. Cells are exported as particle indices plus the
  /// index of the neighbour opposite each vertex (−1: outside the convex
  /// hull), CGAL's convention in both dimensions.
  template <int dim>
  class Delaunay
  {
  public:
    Delaunay();
    ~Delaunay();

    /// (Re)builds the triangulation of the particles with alive[i] != 0.
    /// Always from scratch, by CGAL's range insertion (spatial sort with a
    /// fixed-seed shuffle): the result then depends on the input only, which
    /// incremental vertex removal (whose hole retriangulation depends on
    /// handle addresses) does not guarantee.
    void
    build(const std::vector<Point<dim>> &x, const std::vector<char> &alive);

    /// Whether particle `id` is a vertex (false: it coincides with another).
    bool
    has(unsigned int id) const;

    /// The finite simplices and their neighbours (none in 3D if the
    /// particles are coplanar).
    void
    extract(std::vector<std::array<unsigned int, dim + 1>> &cells, std::vector<std::array<int, dim + 1>> &nbr);

  private:
    struct Implementation;
    std::unique_ptr<Implementation> implementation;
  };
} // namespace pfem_cut::remeshing
