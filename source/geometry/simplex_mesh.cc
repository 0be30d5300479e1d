#include <pfem_cut/geometry/simplex_mesh.h>

#include <deal.II/base/exceptions.h>
#include <deal.II/grid/tria_description.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

namespace pfem_cut
{
  namespace
  {
    template <int dim>
    double
    signed_measure(const std::array<Point<dim>, dim + 1> &x)
    {
      if constexpr (dim == 2)
        return 0.5 * ((x[1][0] - x[0][0]) * (x[2][1] - x[0][1]) -
                      (x[2][0] - x[0][0]) * (x[1][1] - x[0][1]));
      else
        {
          const Tensor<1, 3> a = x[1] - x[0], b = x[2] - x[0], c = x[3] - x[0];
          return scalar_product(a, cross_product_3d(b, c)) / 6.0;
        }
    }

    /// Spreads the low 21 bits of v so that dim-1 zero bits separate them
    /// (the interleaving step of a Morton code).
    template <int dim>
    std::uint64_t
    spread_bits(std::uint64_t v)
    {
      std::uint64_t out = 0;
      for (unsigned int b = 0; b < 21; ++b)
        out |= ((v >> b) & 1u) << (dim * b);
      return out;
    }

    /// The cell order along a Morton (Z-order) curve through the cell
    /// centroids. Neighbouring cells then get neighbouring indices, and
    /// deal.II numbers the DoFs in cell order, so the scatter of the local
    /// matrices into the CSR arrays and the reads of nodal values touch
    /// memory that is close together. The Delaunay triangulation lists its
    /// simplices in allocation order, which is close to random, and cells
    /// that are neighbours in memory share the rows they scatter to.
    template <int dim>
    std::vector<unsigned int>
    morton_order(const SimplexMesh<dim> &mesh)
    {
      const unsigned int      nc = mesh.cells.size();
      std::vector<Point<dim>> centroid(nc);
      Point<dim>              lo, hi;
      for (unsigned int d = 0; d < dim; ++d)
        {
          lo[d] = std::numeric_limits<double>::max();
          hi[d] = std::numeric_limits<double>::lowest();
        }
      for (unsigned int c = 0; c < nc; ++c)
        {
          for (const unsigned int v : mesh.cells[c])
            centroid[c] += mesh.vertices[v] / double(dim + 1);
          for (unsigned int d = 0; d < dim; ++d)
            {
              lo[d] = std::min(lo[d], centroid[c][d]);
              hi[d] = std::max(hi[d], centroid[c][d]);
            }
        }
      double extent = 0;
      for (unsigned int d = 0; d < dim; ++d)
        extent = std::max(extent, hi[d] - lo[d]);
      const double scale = extent > 0 ? double((1u << 21) - 1) / extent : 0.0;

      std::vector<std::pair<std::uint64_t, unsigned int>> key(nc);
      for (unsigned int c = 0; c < nc; ++c)
        {
          std::uint64_t k = 0;
          for (unsigned int d = 0; d < dim; ++d)
            k |= spread_bits<dim>(std::uint64_t((centroid[c][d] - lo[d]) * scale)) << d;
          key[c] = {k, c};
        }
      std::sort(key.begin(), key.end()); // ties broken by the cell index: deterministic
      std::vector<unsigned int> order(nc);
      for (unsigned int c = 0; c < nc; ++c)
        order[c] = key[c].second;
      return order;
    }
  } // namespace

  template <int dim>
  double
  SimplexMesh<dim>::cell_measure(unsigned int c) const
  {
    std::array<Point<dim>, dim + 1> x;
    for (unsigned int v = 0; v <= dim; ++v)
      x[v] = vertices[cells[c][v]];
    return signed_measure<dim>(x);
  }

  template <int dim>
  double
  SimplexMesh<dim>::total_measure() const
  {
    double sum = 0;
    for (unsigned int c = 0; c < cells.size(); ++c)
      sum += cell_measure(c);
    return sum;
  }

  template <int dim>
  void
  SimplexMesh<dim>::orient_positively()
  {
    for (unsigned int c = 0; c < cells.size(); ++c)
      if (cell_measure(c) < 0)
        std::swap(cells[c][0], cells[c][1]);
  }

  template <int dim>
  std::vector<typename SimplexMesh<dim>::BoundaryFace>
  boundary_faces_of(const SimplexMesh<dim> &mesh)
  {
    using Face = std::array<unsigned int, dim>;
    struct Entry
    {
      Face key, face;
    };
    std::vector<Entry> faces;
    faces.reserve(mesh.cells.size() * (dim + 1));
    for (const auto &cell : mesh.cells)
      for (unsigned int skip = 0; skip <= dim; ++skip)
        {
          // Face opposite vertex `skip`, oriented so that its normal points
          // out of a positively oriented cell.
          Face f;
          unsigned int k = 0;
          for (unsigned int v = 0; v <= dim; ++v)
            if (v != skip)
              f[k++] = cell[v];
          if ((dim == 2 && skip == 1) || (dim == 3 && skip % 2 == 0))
            std::swap(f[0], f[1]);
          Face key = f;
          std::sort(key.begin(), key.end());
          faces.push_back({key, f});
        }
    std::sort(faces.begin(), faces.end(),
              [](const Entry &a, const Entry &b) { return a.key < b.key; });
    std::vector<typename SimplexMesh<dim>::BoundaryFace> boundary;
    for (std::size_t i = 0; i < faces.size();)
      {
        std::size_t j = i + 1;
        while (j < faces.size() && faces[j].key == faces[i].key)
          ++j;
        if (j == i + 1)
          boundary.push_back({faces[i].face, 0});
        i = j;
      }
    return boundary;
  }

  template <int dim>
  void
  build_triangulation(const SimplexMesh<dim> &mesh, Triangulation<dim> &tria,
                      double min_relative_measure)
  {
    AssertThrow(!mesh.cells.empty(), ExcMessage("build_triangulation: the mesh has no cells"));
    const double mean = std::abs(mesh.total_measure()) / mesh.cells.size();

    const std::vector<unsigned int> order = morton_order(mesh);
    std::vector<CellData<dim>>      cells(mesh.cells.size());
    for (unsigned int k = 0; k < mesh.cells.size(); ++k)
      {
        const unsigned int c = order[k];
        const double m = mesh.cell_measure(c);
        AssertThrow(m > min_relative_measure * mean,
                    ExcMessage("build_triangulation: cell " + std::to_string(c) +
                               " has measure " + std::to_string(m) +
                               " (mean " + std::to_string(mean) +
                               "): inverted or sliver cells must not reach deal.II"));
        cells[k].vertices.assign(mesh.cells[c].begin(), mesh.cells[c].end());
      }

    const SubCellData subcell = boundary_subcell_data(mesh);

    tria.clear();
    tria.create_triangulation(mesh.vertices, cells, subcell);
  }

  template <int dim>
  SubCellData
  boundary_subcell_data(const SimplexMesh<dim> &mesh)
  {
    SubCellData subcell;
    for (const auto &face : mesh.boundary_faces)
      {
        CellData<dim - 1> f;
        f.vertices.assign(face.vertices.begin(), face.vertices.end());
        f.boundary_id = face.id;
        if constexpr (dim == 2)
          subcell.boundary_lines.push_back(f);
        else
          subcell.boundary_quads.push_back(f);
      }
    return subcell;
  }

  template <int dim>
  double
  triangulation_measure(const Triangulation<dim> &tria)
  {
    double measure = 0;
    for (const auto &cell : tria.active_cell_iterators())
      measure += cell->measure();
    return measure;
  }

  template double triangulation_measure(const Triangulation<2> &);
  template double triangulation_measure(const Triangulation<3> &);
  template SubCellData boundary_subcell_data(const SimplexMesh<2> &);
  template SubCellData boundary_subcell_data(const SimplexMesh<3> &);
  template struct SimplexMesh<2>;
  template struct SimplexMesh<3>;
  template <int dim>
  std::vector<Point<dim>>
  surface_sample(const SimplexMesh<dim> &mesh, unsigned int divisions)
  {
    std::vector<Point<dim>> points = mesh.vertices;
    const double            n      = divisions;
    for (const auto &face : mesh.boundary_faces)
      {
        const Point<dim> &a = mesh.vertices[face.vertices[0]];
        const Point<dim> &b = mesh.vertices[face.vertices[dim - 1]];
        if constexpr (dim == 2)
          for (unsigned int i = 1; i < divisions; ++i)
            points.push_back(a + (i / n) * (b - a));
        else
          {
            const Point<dim> &c = mesh.vertices[face.vertices[1]];
            for (unsigned int i = 0; i <= divisions; ++i)
              for (unsigned int j = 0; i + j <= divisions; ++j)
                points.push_back(a + (i / n) * (b - a) + (j / n) * (c - a));
          }
      }
    return points;
  }

  template std::vector<Point<2>> surface_sample(const SimplexMesh<2> &, unsigned int);
  template std::vector<Point<3>> surface_sample(const SimplexMesh<3> &, unsigned int);
  template std::vector<SimplexMesh<2>::BoundaryFace> boundary_faces_of(const SimplexMesh<2> &);
  template std::vector<SimplexMesh<3>::BoundaryFace> boundary_faces_of(const SimplexMesh<3> &);
  template <int dim>
  std::vector<unsigned int>
  triangulation_cell_vertices(const SimplexMesh<dim> &mesh)
  {
    const std::vector<unsigned int> order = morton_order(mesh);
    std::vector<unsigned int>       cell_vertices(order.size() * (dim + 1));
    for (unsigned int k = 0; k < order.size(); ++k)
      std::copy(mesh.cells[order[k]].begin(), mesh.cells[order[k]].end(), cell_vertices.begin() + k * (dim + 1));
    return cell_vertices;
  }

  template std::vector<unsigned int> triangulation_cell_vertices(const SimplexMesh<2> &);
  template std::vector<unsigned int> triangulation_cell_vertices(const SimplexMesh<3> &);
  template void build_triangulation(const SimplexMesh<2> &, Triangulation<2> &, double);
  template void build_triangulation(const SimplexMesh<3> &, Triangulation<3> &, double);
} // namespace pfem_cut
