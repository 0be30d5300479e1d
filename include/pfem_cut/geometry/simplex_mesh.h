#pragma once

#include <deal.II/base/point.h>
#include <deal.II/base/types.h>
#include <deal.II/grid/tria.h>

#include <array>
#include <vector>

namespace pfem_cut
{
  using namespace dealii;

  /**
   * A conforming simplex mesh as plain arrays: what the initial geometry and
   * the PFEM remesher produce and what becomes a deal.II Triangulation.
   * Vertex k of the mesh is particle k of the cloud it was made from.
   */
  template <int dim>
  struct SimplexMesh
  {
    struct BoundaryFace
    {
      std::array<unsigned int, dim> vertices;
      types::boundary_id            id;
    };

    std::vector<Point<dim>>                       vertices;
    std::vector<std::array<unsigned int, dim + 1>> cells;
    std::vector<BoundaryFace>                     boundary_faces;

    /// Signed measure (area, volume) of cell c.
    double cell_measure(unsigned int c) const;
    /// Sum of the cell measures.
    double total_measure() const;
    /// Orients every cell positively (deal.II wants positive Jacobians).
    void orient_positively();
  };

  /// The vertices, and on every boundary face the points of a barycentric
  /// grid with `divisions` intervals per edge: the surface sampled finely
  /// enough that a tool edge between two coarse particles is seen.
  template <int dim>
  std::vector<Point<dim>> surface_sample(const SimplexMesh<dim> &mesh, unsigned int divisions);

  /// The faces that belong to exactly one cell, oriented as in that cell,
  /// with id 0. Sort-based: O(N log N).
  template <int dim>
  std::vector<typename SimplexMesh<dim>::BoundaryFace>
  boundary_faces_of(const SimplexMesh<dim> &mesh);

  /**
   * Builds `tria` from `mesh` (clear() first, as deal.II 9.4 requires for a
   * rebuild). Boundary ids go through SubCellData; faces not listed get 0.
   * Throws if a cell has (near-)zero measure: no sliver may reach MappingFE.
   * The cells are passed to deal.II in Morton order of their centroids (not
   * in the order of mesh.cells), so that DoFs of neighbouring cells are
   * close in memory; nothing may rely on cell c of `mesh` being active cell
   * c of `tria`.
   */
  template <int dim>
  void
  build_triangulation(const SimplexMesh<dim> &mesh, Triangulation<dim> &tria,
                      double min_relative_measure = 1e-12);

  /// Area (2D) or volume (3D) of a triangulation of straight simplices, the
  /// sum of its cells' measures in active-cell order (GridTools::volume
  /// needs a mapping, and its default is for hexahedra).
  template <int dim>
  double triangulation_measure(const Triangulation<dim> &tria);

  /// The boundary faces of `mesh` with their ids, as deal.II takes them
  /// (boundary lines in 2D, boundary quads in 3D).
  template <int dim>
  SubCellData boundary_subcell_data(const SimplexMesh<dim> &mesh);

  /// The vertex lists of the cells in the order in which build_triangulation()
  /// passes them to deal.II (dim+1 per cell, flattened): active cell c of the
  /// triangulation it builds has vertices [c·(dim+1), (c+1)·(dim+1)), unless
  /// deal.II reorders (P1CsrLayout::matches() checks).
  template <int dim>
  std::vector<unsigned int>
  triangulation_cell_vertices(const SimplexMesh<dim> &mesh);
} // namespace pfem_cut
