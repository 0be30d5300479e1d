// Delaunay triangulation of the particles (Section 3, point 4) by CGAL.
// CGAL is used only in this translation unit (compile time).
#include <pfem_cut/pfem/delaunay.h>

#include <CGAL/Delaunay_triangulation_2.h>
#include <CGAL/Delaunay_triangulation_3.h>
#include <CGAL/Delaunay_triangulation_cell_base_3.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_cell_base_with_info_3.h>
#include <CGAL/Triangulation_data_structure_2.h>
#include <CGAL/Triangulation_data_structure_3.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_3.h>

namespace pfem_cut::remeshing
{
  namespace
  {
    using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;

    inline Kernel::Point_2 to_cgal(const Point<2> &x) { return Kernel::Point_2(x[0], x[1]); }
    inline Kernel::Point_3 to_cgal(const Point<3> &x) { return Kernel::Point_3(x[0], x[1], x[2]); }

    template <int dim>
    struct CgalTypes;

    template <>
    struct CgalTypes<2>
    {
      using Vb  = CGAL::Triangulation_vertex_base_with_info_2<unsigned int, Kernel>;
      using Fb  = CGAL::Triangulation_face_base_with_info_2<int, Kernel>;
      using Tds = CGAL::Triangulation_data_structure_2<Vb, Fb>;
      using DT  = CGAL::Delaunay_triangulation_2<Kernel, Tds>;
      static auto cells_begin(DT &dt) { return dt.finite_faces_begin(); }
      static auto cells_end(DT &dt) { return dt.finite_faces_end(); }
    };

    template <>
    struct CgalTypes<3>
    {
      using Vb  = CGAL::Triangulation_vertex_base_with_info_3<unsigned int, Kernel>;
      using Cb  = CGAL::Triangulation_cell_base_with_info_3<int, Kernel, CGAL::Delaunay_triangulation_cell_base_3<Kernel>>;
      using Tds = CGAL::Triangulation_data_structure_3<Vb, Cb>;
      using DT  = CGAL::Delaunay_triangulation_3<Kernel, Tds>;
      static auto cells_begin(DT &dt) { return dt.finite_cells_begin(); }
      static auto cells_end(DT &dt) { return dt.finite_cells_end(); }
    };
  } // namespace

  template <int dim>
  struct Delaunay<dim>::Implementation
  {
    using Types = CgalTypes<dim>;
    typename Types::DT                              dt;
    std::vector<typename Types::DT::Vertex_handle> handle;
  };

  template <int dim>
  Delaunay<dim>::Delaunay()
    : implementation(std::make_unique<Implementation>())
  {}

  template <int dim>
  Delaunay<dim>::~Delaunay() = default;

  template <int dim>
  void
  Delaunay<dim>::build(const std::vector<Point<dim>> &x, const std::vector<char> &alive)
  {
    auto &dt = implementation->dt;
    dt.clear();
    std::vector<std::pair<decltype(to_cgal(x[0])), unsigned int>> p;
    p.reserve(x.size());
    for (unsigned int i = 0; i < x.size(); ++i)
      if (alive[i])
        p.emplace_back(to_cgal(x[i]), i);
    dt.insert(p.begin(), p.end());
    auto &handle = implementation->handle;
    handle.assign(x.size(), typename Implementation::Types::DT::Vertex_handle());
    for (auto v = dt.finite_vertices_begin(); v != dt.finite_vertices_end(); ++v)
      handle[v->info()] = v;
  }

  template <int dim>
  bool
  Delaunay<dim>::has(unsigned int id) const
  {
    return implementation->handle[id] != typename Implementation::Types::DT::Vertex_handle();
  }

  template <int dim>
  void
  Delaunay<dim>::extract(std::vector<std::array<unsigned int, dim + 1>> &cells,
                         std::vector<std::array<int, dim + 1>>          &nbr)
  {
    using Types = typename Implementation::Types;
    auto &dt    = implementation->dt;
    if (dt.dimension() < dim)
      {
        cells.clear();
        nbr.clear();
        return;
      }
    int k = 0;
    for (auto c = Types::cells_begin(dt); c != Types::cells_end(dt); ++c)
      c->info() = k++;
    cells.resize(k);
    nbr.resize(k);
    k = 0;
    for (auto c = Types::cells_begin(dt); c != Types::cells_end(dt); ++c, ++k)
      for (int i = 0; i <= dim; ++i)
        {
          cells[k][i]  = c->vertex(i)->info();
          const auto n = c->neighbor(i);
          nbr[k][i]    = dt.is_infinite(n) ? -1 : n->info();
        }
  }

  template class Delaunay<2>;
  template class Delaunay<3>;
} // namespace pfem_cut::remeshing
