// PFEM mesh regeneration (Section 3, points 3–4; Sections 3.1, 3.2).
// CGAL is used only in this translation unit (compile time).
#include <pfem_cut/base/input_error.h>
#include <pfem_cut/pfem/remesher.h>

#include <deal.II/base/exceptions.h>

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

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cmath>
#include <limits>
#include <numeric>
#include <sstream>

namespace pfem_cut
{
  // ------------------------------------------------------------------ parameters

  void
  RemeshParameters::declare_parameters(ParameterHandler &prm)
  {
    prm.enter_subsection("Remeshing");
    prm.declare_entry("Interval", "1", Patterns::Integer(0),
                      "Remesh every this many steps (Section 3: every step). 0 = never.");
    prm.declare_entry("Alpha", "1.3", Patterns::Double(),
                      "α-shape factor: a simplex whose circumradius exceeds α·h (h = local mean "
                      "nodal spacing) and that is connected to the outside is removed (Section 3.1). "
                      "Regular simplices have R/h ≈ 0.6–0.7, so α must be ≥ 0.8.");
    prm.declare_entry("Alpha radius", "smallest enclosing", Patterns::Selection("smallest enclosing|circumradius"),
                      "Size of a simplex in the α test: the radius of its smallest enclosing ball "
                      "(= circumradius unless the circumcentre lies outside), or the plain "
                      "circumradius, which also removes flat boundary caps (see doc/pfem.md).");
    prm.declare_entry("Critical length factor", "0.2", Patterns::Double(),
                      "One node of every edge shorter than this times h is removed (Section 3.1).");
    prm.declare_entry("Sliver factor", "0.01", Patterns::Double(),
                      "A simplex whose measure is below this times the regular simplex of edge h is a "
                      "sliver: removed at the boundary, a node removed inside (Section 3.1).");
    prm.declare_entry("Sliver edge removal", "true", Patterns::Bool(),
                      "3D only: a sliver among the simplices that pass the radius test is first "
                      "removed by edge removal (the tetrahedra around one of its edges are "
                      "re-tetrahedralised, same volume, no particle lost); only slivers this cannot "
                      "fix lose a node (doc/pfem.md). false = node removal only (the paper).");
    prm.declare_entry("Obstacle depth factor", "0.1", Patterns::Double(),
                      "With a rigid tool: a Delaunay simplex whose centroid or an edge midpoint lies "
                      "deeper than this times h inside the tool is removed by the α-shape whatever its "
                      "size, so that the particles along a curved tool edge stay on the boundary and in "
                      "contact (doc/pfem.md).");
    prm.declare_entry("Adaptive refinement", "false", Patterns::Bool(),
                      "Insert/remove particles by equidistribution of plastic power (Section 3.2).");
    prm.declare_entry("Refinement tolerance", "1", Patterns::Double(),
                      "TOL: elements whose plastic power ∫σ_y ξ̇ dV exceeds it get a new particle "
                      "[W; W/m in plane strain].");
    prm.declare_entry("Coarsening factor", "0.01", Patterns::Double(),
                      "An interior particle whose cells all have plastic power below this times TOL "
                      "is removed (respecting Maximum element size).");
    prm.declare_entry("Minimum element size", "0", Patterns::Double(),
                      "No refinement of elements whose mean edge length is below this [m].");
    prm.declare_entry("Maximum element size", "1e30", Patterns::Double(),
                      "No coarsening that would make elements larger than this (mean edge) [m].");
    prm.declare_entry("Insertion rule", "centroid", Patterns::Selection("centroid|circumcenter|longest edge"),
                      "Where a refined element gets its particle. 'circumcenter' falls back to the "
                      "centroid if the circumcentre lies outside the element; 'longest edge' inserts at "
                      "the midpoint (on the surface for boundary edges, with the common tags).");
    prm.declare_entry("Free surface id", "100", Patterns::Integer(0, 255),
                      "Boundary id of new boundary faces whose vertices share no initial boundary id.");
    prm.declare_entry("Maximum volume loss fraction", "0.01", Patterns::Double(),
                      "The remesh (and the step) fails if the area/volume changes by more than this.");
    prm.declare_entry("Preserve material", "auto", Patterns::Selection("auto|true|false"),
                      "A simplex that fails the alpha test but whose centroid lies inside the previous "
                      "mesh is material that grew (e.g. the stretched back of the chip), not a gap: it "
                      "gets a particle at its centroid instead of being removed. false = the plain "
                      "alpha-shape, which carves such simplices out of the surface. auto = true in 2D, "
                      "false in 3D, where it made the cut3d scene fail (doc/pfem.md).");
    prm.declare_entry("Minimum cells per body", "1", Patterns::Integer(1),
                      "Bodies with fewer cells are dropped (counted as volume loss).");
    prm.leave_subsection();
  }

  void
  RemeshParameters::parse_parameters(ParameterHandler &prm)
  {
    prm.enter_subsection("Remeshing");
    interval               = prm.get_integer("Interval");
    alpha                  = prm.get_double("Alpha");
    alpha_radius           = prm.get("Alpha radius") == "circumradius" ? AlphaRadius::circumradius :
                                                                          AlphaRadius::smallest_enclosing;
    critical_length_factor = prm.get_double("Critical length factor");
    sliver_factor          = prm.get_double("Sliver factor");
    sliver_edge_removal    = prm.get_bool("Sliver edge removal");
    obstacle_depth_factor  = prm.get_double("Obstacle depth factor");
    adaptive_refinement    = prm.get_bool("Adaptive refinement");
    refinement_tolerance   = prm.get_double("Refinement tolerance");
    coarsening_factor      = prm.get_double("Coarsening factor");
    min_element_size       = prm.get_double("Minimum element size");
    max_element_size       = prm.get_double("Maximum element size");
    const std::string rule = prm.get("Insertion rule");
    insertion_rule         = rule == "circumcenter" ? InsertionRule::circumcenter :
                             rule == "longest edge" ? InsertionRule::longest_edge :
                                                      InsertionRule::centroid;
    free_surface_id        = prm.get_integer("Free surface id");
    max_measure_change     = prm.get_double("Maximum volume loss fraction");
    {
      const std::string pm = prm.get("Preserve material");
      preserve_material    = pm == "true"  ? PreserveMaterial::on :
                             pm == "false" ? PreserveMaterial::off :
                                             PreserveMaterial::automatic;
    }
    min_cells_per_body     = prm.get_integer("Minimum cells per body");
    prm.leave_subsection();
    check();
  }

  void
  RemeshParameters::check() const
  {
    const std::string s = "Remeshing/";
    require_input(std::isfinite(alpha) && alpha >= 0.8, s + "Alpha",
                  "= " + std::to_string(alpha) +
                    " is too small to keep the block in one piece: even regular simplices have "
                    "circumradius/h ≈ 0.6–0.7; use ≥ 0.8 (default 1.3)");
    require_input(alpha <= 100, s + "Alpha", "= " + std::to_string(alpha) + " is too large to detect any boundary");
    require_input(critical_length_factor >= 0 && critical_length_factor < 0.9, s + "Critical length factor",
                  "must be in [0, 0.9)");
    require_input(sliver_factor >= 0 && sliver_factor < 0.5, s + "Sliver factor", "must be in [0, 0.5)");
    require_input(std::isfinite(obstacle_depth_factor) && obstacle_depth_factor > 0, s + "Obstacle depth factor",
                  "must be > 0 (got " + std::to_string(obstacle_depth_factor) + ")");
    require_input(refinement_tolerance > 0, s + "Refinement tolerance", "TOL must be > 0");
    require_input(coarsening_factor >= 0 && coarsening_factor < 1, s + "Coarsening factor", "must be in [0, 1)");
    require_input(min_element_size >= 0, s + "Minimum element size", "must be ≥ 0");
    require_input(max_element_size > min_element_size, s + "Maximum element size",
                  "must exceed Minimum element size (" + std::to_string(min_element_size) + ")");
    require_input(max_measure_change > 0 && max_measure_change < 1, s + "Maximum volume loss fraction",
                  "must be in (0, 1)");
  }

  std::string
  RemeshReport::summary() const
  {
    std::ostringstream o;
    o << (success ? "remesh ok" : "remesh FAILED") << ": particles " << particles_in << " -> " << particles_out
      << " (removed: short edge " << removed_short_edge << ", sliver " << removed_sliver << ", duplicate "
      << removed_duplicate << ", isolated " << removed_isolated << ", coarsening " << removed_coarsening
      << ", small body " << removed_small_body << "; inserted " << inserted
      << (inserted_preserving ? " (" + std::to_string(inserted_preserving) + " preserving material)" : std::string())
      << "), cells " << cells
      << " (alpha removed " << alpha_removed_cells
      << (flipped_sliver ? ", slivers flipped " + std::to_string(flipped_sliver) : std::string()) << "), bodies "
      << bodies << (bodies_merged ? " (" + std::to_string(bodies_merged) + " merged)" : std::string())
      << ", measure " << measure_before
      << " -> " << measure_after << " (rel. change " << relative_change << "), " << seconds_total << " s";
    if (!success)
      o << ": " << message;
    return o.str();
  }

  // ------------------------------------------------------------------ CGAL backends

  namespace
  {
    using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;

    /// Thin traits around CGAL's Delaunay triangulations, so that the
    /// algorithm below is written once for dim = 2, 3. Cells are exported as
    /// particle ids plus the index of the neighbour opposite each vertex
    /// (−1: outside the convex hull), CGAL's convention in both dimensions.
    template <int dim>
    class Delaunay;

    inline Kernel::Point_2 to_cgal(const Point<2> &x) { return Kernel::Point_2(x[0], x[1]); }
    inline Kernel::Point_3 to_cgal(const Point<3> &x) { return Kernel::Point_3(x[0], x[1], x[2]); }

    /// (Re)builds `dt` from the particles with alive[i] != 0, vertex info =
    /// particle index, and the index → vertex handle table. Always from
    /// scratch, by CGAL's range insertion (spatial sort with a fixed-seed
    /// shuffle): the result then depends on the input only, which
    /// incremental vertex removal (whose hole retriangulation depends on
    /// handle addresses) does not guarantee.
    template <class DT, int dim>
    void
    build_delaunay(DT &dt, std::vector<typename DT::Vertex_handle> &handle, const std::vector<Point<dim>> &x,
                   const std::vector<char> &alive)
    {
      dt.clear();
      std::vector<std::pair<decltype(to_cgal(x[0])), unsigned int>> p;
      p.reserve(x.size());
      for (unsigned int i = 0; i < x.size(); ++i)
        if (alive[i])
          p.emplace_back(to_cgal(x[i]), i);
      dt.insert(p.begin(), p.end());
      handle.assign(x.size(), typename DT::Vertex_handle());
      for (auto v = dt.finite_vertices_begin(); v != dt.finite_vertices_end(); ++v)
        handle[v->info()] = v;
    }

    template <>
    class Delaunay<2>
    {
      using Vb  = CGAL::Triangulation_vertex_base_with_info_2<unsigned int, Kernel>;
      using Fb  = CGAL::Triangulation_face_base_with_info_2<int, Kernel>;
      using Tds = CGAL::Triangulation_data_structure_2<Vb, Fb>;
      using DT  = CGAL::Delaunay_triangulation_2<Kernel, Tds>;
      DT                             dt;
      std::vector<DT::Vertex_handle> handle;

    public:
      void
      build(const std::vector<Point<2>> &x, const std::vector<char> &alive)
      {
        build_delaunay(dt, handle, x, alive);
      }
      bool has(unsigned int id) const { return handle[id] != DT::Vertex_handle(); }
      void
      extract(std::vector<std::array<unsigned int, 3>> &cells, std::vector<std::array<int, 3>> &nbr)
      {
        int k = 0;
        for (auto f = dt.finite_faces_begin(); f != dt.finite_faces_end(); ++f)
          f->info() = k++;
        cells.resize(k);
        nbr.resize(k);
        k = 0;
        for (auto f = dt.finite_faces_begin(); f != dt.finite_faces_end(); ++f, ++k)
          for (int i = 0; i < 3; ++i)
            {
              cells[k][i] = f->vertex(i)->info();
              const auto n = f->neighbor(i);
              nbr[k][i]    = dt.is_infinite(n) ? -1 : n->info();
            }
      }
    };

    template <>
    class Delaunay<3>
    {
      using Vb  = CGAL::Triangulation_vertex_base_with_info_3<unsigned int, Kernel>;
      using Cb  = CGAL::Triangulation_cell_base_with_info_3<int, Kernel, CGAL::Delaunay_triangulation_cell_base_3<Kernel>>;
      using Tds = CGAL::Triangulation_data_structure_3<Vb, Cb>;
      using DT  = CGAL::Delaunay_triangulation_3<Kernel, Tds>;
      DT                             dt;
      std::vector<DT::Vertex_handle> handle;

    public:
      void
      build(const std::vector<Point<3>> &x, const std::vector<char> &alive)
      {
        build_delaunay(dt, handle, x, alive);
      }
      bool has(unsigned int id) const { return handle[id] != DT::Vertex_handle(); }
      void
      extract(std::vector<std::array<unsigned int, 4>> &cells, std::vector<std::array<int, 4>> &nbr)
      {
        if (dt.dimension() < 3)
          {
            cells.clear();
            nbr.clear();
            return;
          }
        int k = 0;
        for (auto c = dt.finite_cells_begin(); c != dt.finite_cells_end(); ++c)
          c->info() = k++;
        cells.resize(k);
        nbr.resize(k);
        k = 0;
        for (auto c = dt.finite_cells_begin(); c != dt.finite_cells_end(); ++c, ++k)
          for (int i = 0; i < 4; ++i)
            {
              cells[k][i] = c->vertex(i)->info();
              const auto n = c->neighbor(i);
              nbr[k][i]    = dt.is_infinite(n) ? -1 : n->info();
            }
      }
    };

    // ---------------------------------------------------------------- geometry

    template <int dim>
    using Simplex = std::array<Point<dim>, dim + 1>;

    template <int dim>
    double
    signed_measure(const Simplex<dim> &x)
    {
      if constexpr (dim == 2)
        return 0.5 * ((x[1][0] - x[0][0]) * (x[2][1] - x[0][1]) - (x[2][0] - x[0][0]) * (x[1][1] - x[0][1]));
      else
        return scalar_product(x[1] - x[0], cross_product_3d(x[2] - x[0], x[3] - x[0])) / 6.0;
    }

    /// Circumcentre relative to x[0]; infinite for a flat simplex.
    template <int dim>
    Tensor<1, dim>
    circumcenter_offset(const Simplex<dim> &x)
    {
      Tensor<1, dim> r;
      if constexpr (dim == 2)
        {
          const Tensor<1, 2> a = x[1] - x[0], b = x[2] - x[0];
          const double       d = 2.0 * (a[0] * b[1] - a[1] * b[0]);
          if (d == 0)
            {
              for (unsigned int d2 = 0; d2 < dim; ++d2)
                r[d2] = std::numeric_limits<double>::infinity();
              return r;
            }
          r[0] = (b[1] * a.norm_square() - a[1] * b.norm_square()) / d;
          r[1] = (a[0] * b.norm_square() - b[0] * a.norm_square()) / d;
        }
      else
        {
          const Tensor<1, 3> a = x[1] - x[0], b = x[2] - x[0], c = x[3] - x[0];
          const double       d = 2.0 * scalar_product(a, cross_product_3d(b, c));
          if (d == 0)
            {
              for (unsigned int d2 = 0; d2 < dim; ++d2)
                r[d2] = std::numeric_limits<double>::infinity();
              return r;
            }
          r = (a.norm_square() * cross_product_3d(b, c) + b.norm_square() * cross_product_3d(c, a) +
               c.norm_square() * cross_product_3d(a, b)) /
              d;
        }
      return r;
    }

    /// Measure of the regular simplex with edge h: the reference of the
    /// sliver test (Section 3.1, "a fraction of the mean").
    template <int dim>
    double
    regular_measure(double h)
    {
      return dim == 2 ? std::sqrt(3.0) / 4.0 * h * h : h * h * h / (6.0 * std::sqrt(2.0));
    }

    template <int dim>
    constexpr std::array<std::array<unsigned int, 2>, dim *(dim + 1) / 2>
    edges()
    {
      if constexpr (dim == 2)
        return {{{{0, 1}}, {{1, 2}}, {{0, 2}}}};
      else
        return {{{{0, 1}}, {{0, 2}}, {{0, 3}}, {{1, 2}}, {{1, 3}}, {{2, 3}}}};
    }

    /// Barycentric coordinates of p in x.
    template <int dim>
    std::array<double, dim + 1>
    barycentric(const Simplex<dim> &x, const Point<dim> &p)
    {
      const double                m = signed_measure<dim>(x);
      std::array<double, dim + 1> l;
      for (unsigned int i = 0; i <= dim; ++i)
        {
          Simplex<dim> y = x;
          y[i]           = p;
          l[i]           = signed_measure<dim>(y) / m;
        }
      return l;
    }

    /// Radius of the smallest ball containing the simplex: the circumradius
    /// if the circumcentre lies inside (every well-shaped simplex), else the
    /// smallest ball of a face or an edge that contains all vertices. It
    /// measures the *extent* of a simplex, unlike the circumradius, which
    /// also blows up for flat "caps" that are perfectly good material.
    template <int dim>
    double
    enclosing_radius(const Simplex<dim> &x)
    {
      const Tensor<1, dim> off = circumcenter_offset<dim>(x);
      const double         R   = off.norm();
      if (std::isfinite(R))
        {
          const auto l = barycentric<dim>(x, x[0] + off);
          if (*std::min_element(l.begin(), l.end()) >= 0)
            return R;
        }
      auto contains = [&](const Point<dim> &c, double r) {
        for (const auto &v : x)
          if (v.distance(c) > r * (1 + 1e-12))
            return false;
        return true;
      };
      double best = std::numeric_limits<double>::infinity();
      for (const auto &e : edges<dim>())
        {
          const Point<dim> c = 0.5 * (x[e[0]] + x[e[1]]);
          const double     r = 0.5 * x[e[0]].distance(x[e[1]]);
          if (r < best && contains(c, r))
            best = r;
        }
      if constexpr (dim == 3)
        for (unsigned int skip = 0; skip < 4; ++skip)
          {
            std::array<Point<3>, 3> t;
            unsigned int            k = 0;
            for (unsigned int v = 0; v < 4; ++v)
              if (v != skip)
                t[k++] = x[v];
            const Tensor<1, 3> ab = t[1] - t[0], ac = t[2] - t[0], n = cross_product_3d(ab, ac);
            if (n.norm_square() == 0)
              continue;
            const Point<3> c = t[0] + (ac.norm_square() * cross_product_3d(n, ab) +
                                       ab.norm_square() * cross_product_3d(ac, n)) /
                                        (2 * n.norm_square());
            const double r = c.distance(t[0]);
            if (r < best && contains(c, r))
              best = r;
          }
      return std::isfinite(best) ? best : R;
    }

    /// Quality of a tetrahedron for the sliver test: signed volume over the
    /// volume of the regular tetrahedron with the same mean edge length
    /// (1 = regular, < Sliver factor = sliver, ≤ 0 = inverted).
    inline double
    tet_quality(const Point<3> &p0, const Point<3> &p1, const Point<3> &p2, const Point<3> &p3)
    {
      const double v = scalar_product(p1 - p0, cross_product_3d(p2 - p0, p3 - p0)) / 6.0;
      const double l = (p0.distance(p1) + p0.distance(p2) + p0.distance(p3) + p1.distance(p2) +
                        p1.distance(p3) + p2.distance(p3)) / 6.0;
      return l > 0 ? v / regular_measure<3>(l) : -1.0;
    }

    /// Slivers of a 3D Delaunay mesh removed by *edge removal*
    /// (Shewchuk's flip generalising the 3-2 flip) instead of node removal.
    ///
    /// Why: the particles of a structured 3D lattice are co-spherical in
    /// groups of eight; once they move a little, the Delaunay triangulation
    /// of the nearly co-spherical sets contains flat tetrahedra spanning four
    /// nearly co-planar, co-circular particles (a lattice square or a
    /// diagonal rectangle). They are Delaunay (small circumradius), so no
    /// radius test sees them, and removing a node for each removed 24% of the
    /// particles of a 3D cutting block in six remeshes. The neighbourhood of
    /// such a sliver can always be tetrahedralised well: the sliver is only
    /// the Delaunay tie-break between two diagonals.
    ///
    /// Called before the α-shape with keep = "passes the radius test". For
    /// a kept sliver, each of its six edges (a, b) whose ring is closed and
    /// kept is tried: the ring r_0 … r_{m-1} of vertices
    /// around it (m ≤ 8) is triangulated optimally (dynamic programming over
    /// the polygon triangulations, maximising the smallest tet_quality) and
    /// the m tets around (a, b) are replaced by 2(m−2) tets (a, T), (b, T).
    /// The best edge is used if its worst new tet is no sliver. The outer
    /// faces of the ring are unchanged, so the covered volume is exactly the
    /// same, the boundary and the α-shape are untouched, no particle is
    /// removed. Slivers it cannot fix keep the node removal (the paper's
    /// rule, Section 3.1). A sliver whose neighbours were changed in this
    /// call waits for the next call. Deterministic (index order).
    ///
    /// Input: cells, their neighbours (−1 = hull) and keep flags. Output:
    /// the new cells (old kept order with the removed ones dropped, new ones
    /// appended), their neighbours rebuilt from shared faces, keep, and for
    /// every output cell its index in the input (−1: new). Returns the
    /// number of slivers removed.
    unsigned int
    remove_slivers_by_edge_removal(const std::vector<Point<3>>             &x,
                                   std::vector<std::array<unsigned int, 4>> &cells,
                                   std::vector<std::array<int, 4>>          &nbr,
                                   std::vector<char>                        &keep,
                                   std::vector<int>                         &origin,
                                   double                                    sliver_factor)
    {
      constexpr unsigned int max_ring = 8;
      const unsigned int     nc       = cells.size();
      std::vector<char>      changed(nc, 0);
      std::vector<std::array<unsigned int, 4>> added;
      unsigned int                             fixed = 0;

      auto quality = [&](unsigned int c) {
        const auto &v = cells[c];
        return std::abs(tet_quality(x[v[0]], x[v[1]], x[v[2]], x[v[3]]));
      };
      auto position_of = [&](unsigned int c, unsigned int vertex) {
        for (unsigned int i = 0; i < 4; ++i)
          if (cells[c][i] == vertex)
            return i;
        return 4u;
      };

      std::array<unsigned int, max_ring>                     ring;
      std::array<int, max_ring>                              ring_cells;
      std::array<std::array<double, max_ring>, max_ring>     Q;
      std::array<std::array<unsigned int, max_ring>, max_ring> K;
      std::vector<std::array<unsigned int, 4>>               plan, best_plan;
      std::vector<std::pair<unsigned int, unsigned int>>     stack; // reused: no allocation per candidate edge
      std::vector<int>                                       best_cells;

      for (unsigned int c = 0; c < nc; ++c)
        {
          if (!keep[c] || changed[c] || !(quality(c) < sliver_factor))
            continue;
          double best_q = -std::numeric_limits<double>::infinity();
          best_plan.clear();
          best_cells.clear();
          for (const auto &e : edges<3>())
            {
              unsigned int a = cells[c][e[0]], b = cells[c][e[1]];
              unsigned int o[2], k = 0;
              for (unsigned int i = 0; i < 4; ++i)
                if (i != e[0] && i != e[1])
                  o[k++] = i;
              // Walk around the edge (a, b): across the face opposite the
              // previous ring vertex, which contains a, b and the next one.
              unsigned int m = 0;
              ring[m]        = cells[c][o[0]];
              ring_cells[m]  = c;
              ++m;
              ring[m]            = cells[c][o[1]];
              unsigned int prev  = ring[0], next = ring[1];
              int          cur   = c;
              bool         ok    = true;
              while (true)
                {
                  const int n = nbr[cur][position_of(cur, prev)];
                  if (n < 0 || !keep[n] || changed[n] || n == int(c))
                    {
                      ok = false;
                      break;
                    }
                  unsigned int w = numbers::invalid_unsigned_int;
                  for (const unsigned int v : cells[n])
                    if (v != a && v != b && v != next)
                      w = v;
                  if (m + 1 > max_ring)
                    {
                      ok = false;
                      break;
                    }
                  ring_cells[m] = n;
                  if (w == ring[0])
                    {
                      ++m; // closed: m cells, m vertices
                      break;
                    }
                  ++m;
                  if (m >= max_ring)
                    {
                      ok = false;
                      break;
                    }
                  ring[m] = w;
                  prev    = next;
                  next    = w;
                  cur     = n;
                }
              if (!ok || m < 3)
                continue;
              // Orient the ring positively about a → b.
              double total = 0, old_q = std::numeric_limits<double>::infinity();
              for (unsigned int i = 0; i < m; ++i)
                {
                  total += scalar_product(x[b] - x[a], cross_product_3d(x[ring[i]] - x[a], x[ring[(i + 1) % m]] - x[a]));
                  old_q = std::min(old_q, quality(ring_cells[i]));
                }
              if (total < 0)
                std::swap(a, b);
              // New tets for the triangle (i, k, j), i < k < j in ring order:
              // (r_i, r_k, r_j, b) and (r_i, r_j, r_k, a), both positive.
              auto q3 = [&](unsigned int i, unsigned int kk, unsigned int j) {
                return std::min(tet_quality(x[ring[i]], x[ring[kk]], x[ring[j]], x[b]),
                                tet_quality(x[ring[i]], x[ring[j]], x[ring[kk]], x[a]));
              };
              for (unsigned int i = 0; i + 1 < m; ++i)
                Q[i][i + 1] = std::numeric_limits<double>::infinity();
              for (unsigned int len = 2; len < m; ++len)
                for (unsigned int i = 0; i + len < m; ++i)
                  {
                    const unsigned int j = i + len;
                    Q[i][j]              = -std::numeric_limits<double>::infinity();
                    for (unsigned int kk = i + 1; kk < j; ++kk)
                      {
                        const double q = std::min({Q[i][kk], Q[kk][j], q3(i, kk, j)});
                        if (q > Q[i][j])
                          Q[i][j] = q, K[i][j] = kk;
                      }
                  }
              const double q = Q[0][m - 1];
              if (!(q > best_q) || !(q > old_q))
                continue;
              plan.clear();
              stack.assign(1, {0u, m - 1});
              while (!stack.empty())
                {
                  const auto [i, j] = stack.back();
                  stack.pop_back();
                  if (j < i + 2)
                    continue;
                  const unsigned int kk = K[i][j];
                  plan.push_back({{ring[i], ring[kk], ring[j], b}});
                  plan.push_back({{ring[i], ring[j], ring[kk], a}});
                  stack.emplace_back(i, kk);
                  stack.emplace_back(kk, j);
                }
              best_q    = q;
              best_plan = plan;
              best_cells.assign(ring_cells.begin(), ring_cells.begin() + m);
            }
          if (best_plan.empty() || !(best_q >= sliver_factor))
            continue;
          for (const int rc : best_cells)
            changed[rc] = 1;
          added.insert(added.end(), best_plan.begin(), best_plan.end());
          ++fixed;
        }
      if (fixed == 0)
        {
          origin.resize(nc);
          std::iota(origin.begin(), origin.end(), 0);
          return 0;
        }

      // Compact (survivors in order, then the new cells) and rebuild the
      // neighbours from shared faces.
      std::vector<std::array<unsigned int, 4>> out;
      std::vector<char>                        out_keep;
      origin.clear();
      for (unsigned int c = 0; c < nc; ++c)
        if (!changed[c])
          {
            out.push_back(cells[c]);
            out_keep.push_back(keep[c]);
            origin.push_back(c);
          }
      for (const auto &t : added)
        {
          out.push_back(t);
          out_keep.push_back(1);
          origin.push_back(-1);
        }
      const unsigned int n_out = out.size();
      std::vector<std::pair<std::array<unsigned int, 3>, unsigned int>> faces;
      faces.reserve(4 * std::size_t(n_out));
      for (unsigned int c = 0; c < n_out; ++c)
        for (unsigned int i = 0; i < 4; ++i)
          {
            std::array<unsigned int, 3> f;
            unsigned int                k = 0;
            for (unsigned int v = 0; v < 4; ++v)
              if (v != i)
                f[k++] = out[c][v];
            std::sort(f.begin(), f.end());
            faces.emplace_back(f, 4 * c + i);
          }
      std::sort(faces.begin(), faces.end());
      std::vector<std::array<int, 4>> out_nbr(n_out, {{-1, -1, -1, -1}});
      for (std::size_t i = 0; i + 1 < faces.size(); ++i)
        if (faces[i].first == faces[i + 1].first)
          {
            const unsigned int f0 = faces[i].second, f1 = faces[i + 1].second;
            out_nbr[f0 / 4][f0 % 4] = f1 / 4;
            out_nbr[f1 / 4][f1 % 4] = f0 / 4;
            ++i;
          }
      cells.swap(out);
      nbr.swap(out_nbr);
      keep.swap(out_keep);
      return fixed;
    }

    /// 3D: a boundary face whose three particles share two or more tags
    /// (all three come from an edge of the initial box, e.g. the top-back
    /// edge once it is drawn into the chip) would get the lowest shared tag,
    /// which is right only if the face lies on that side: a face of the back
    /// plane made of three top-back-edge particles got the top id and lost
    /// the back face's boundary condition (u_z = 0 in prm/cut3d.prm; measured
    /// 6 particles up to 1.2 µm off the plane). Such a face takes, among its
    /// edge-neighbours on the boundary whose id is one of its shared tags and
    /// who are themselves unambiguous, the id of the one whose normal is the
    /// most parallel to its own. Faces with no such neighbour keep the
    /// lowest tag. 2D has no such faces (only corners carry two tags).
    void
    resolve_ambiguous_face_ids(SimplexMesh<3> &mesh, const std::vector<std::uint64_t> &tags)
    {
      auto &faces = mesh.boundary_faces;
      const unsigned int nf = faces.size();
      std::vector<std::uint64_t> common(nf, ~std::uint64_t(0));
      std::vector<char>          ambiguous(nf, 0);
      bool                       any = false;
      for (unsigned int f = 0; f < nf; ++f)
        {
          for (const unsigned int v : faces[f].vertices)
            common[f] &= tags[v];
          ambiguous[f] = __builtin_popcountll(common[f]) >= 2;
          any          = any || ambiguous[f];
        }
      if (!any)
        return;
      auto normal = [&](unsigned int f) {
        const auto    &v = faces[f].vertices;
        const Tensor<1, 3> n = cross_product_3d(mesh.vertices[v[1]] - mesh.vertices[v[0]],
                                                mesh.vertices[v[2]] - mesh.vertices[v[0]]);
        const double       l = n.norm();
        return l > 0 ? Tensor<1, 3>(n / l) : n;
      };
      // Edge -> boundary faces (sorted keys).
      std::vector<std::pair<std::pair<unsigned int, unsigned int>, unsigned int>> edge_face;
      edge_face.reserve(3 * std::size_t(nf));
      for (unsigned int f = 0; f < nf; ++f)
        for (unsigned int i = 0; i < 3; ++i)
          {
            const unsigned int a = faces[f].vertices[i], b = faces[f].vertices[(i + 1) % 3];
            edge_face.push_back({{std::min(a, b), std::max(a, b)}, f});
          }
      std::sort(edge_face.begin(), edge_face.end());
      std::vector<types::boundary_id> id(nf);
      for (unsigned int f = 0; f < nf; ++f)
        id[f] = faces[f].id;
      for (unsigned int f = 0; f < nf; ++f)
        {
          if (!ambiguous[f])
            continue;
          const Tensor<1, 3> n    = normal(f);
          double             best = -2;
          for (unsigned int i = 0; i < 3; ++i)
            {
              const unsigned int a = faces[f].vertices[i], b = faces[f].vertices[(i + 1) % 3];
              const std::pair<unsigned int, unsigned int> key(std::min(a, b), std::max(a, b));
              for (auto it = std::lower_bound(edge_face.begin(), edge_face.end(), std::make_pair(key, 0u));
                   it != edge_face.end() && it->first == key; ++it)
                {
                  const unsigned int g = it->second;
                  if (g == f || ambiguous[g] || faces[g].id >= 64 || !((common[f] >> faces[g].id) & 1))
                    continue;
                  // boundary_faces_of orients both normals outwards.
                  const double c = scalar_product(n, normal(g));
                  if (c > best)
                    best = c, id[f] = faces[g].id;
                }
            }
        }
      for (unsigned int f = 0; f < nf; ++f)
        faces[f].id = id[f];
    }

    inline double
    seconds_since(const std::chrono::steady_clock::time_point &t0)
    {
      return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
  } // namespace

  // ------------------------------------------------------------------ Remesher

  template <int dim>
  Remesher<dim>::Remesher(const RemeshParameters &parameters)
    : parameters(parameters)
  {
    parameters.check();
  }

  template <int dim>
  RemeshResult<dim>
  Remesher<dim>::remesh(const ParticleCloud<dim> &input,
                        double                    measure_before,
                        unsigned int              bodies_before,
                        unsigned int              plastic_power_field) const
  {
    using Cell          = std::array<unsigned int, dim + 1>;
    const auto  t_start = std::chrono::steady_clock::now();
    const auto &P       = parameters;

    AssertThrow(input.boundary_tags.empty() || input.boundary_tags.size() == input.size(),
                ExcMessage("Remesher: " + std::to_string(input.boundary_tags.size()) + " tag masks for " +
                           std::to_string(input.size()) + " particles"));
    AssertThrow(input.values.size() == std::size_t(input.size()) * input.n_fields(),
                ExcMessage("Remesher: the cloud has " + std::to_string(input.values.size()) + " nodal values, expected " +
                           std::to_string(input.size()) + " particles x " + std::to_string(input.n_fields()) +
                           " fields"));
    AssertThrow(plastic_power_field == numbers::invalid_unsigned_int || plastic_power_field < input.n_fields(),
                ExcMessage("Remesher: plastic power field " + std::to_string(plastic_power_field) + " of " +
                           std::to_string(input.n_fields())));

    RemeshResult<dim> result;
    RemeshReport     &rep = result.report;
    rep.particles_in      = input.size();
    rep.measure_before    = measure_before;

    // Working copy of the particles; inserted particles are appended.
    ParticleCloud<dim> work = input;
    work.boundary_tags.resize(work.size(), 0);
    const unsigned int nf = work.n_fields();

    // 3. Delaunay of all particles (Section 3, point 4).
    auto       t0 = std::chrono::steady_clock::now();
    Delaunay<dim> dt;
    std::vector<char> alive(work.size(), 1);
    dt.build(work.positions, alive);
    rep.seconds_delaunay += seconds_since(t0);
    for (unsigned int p = 0; p < work.size(); ++p)
      {
        alive[p] = dt.has(p);
        rep.removed_duplicate += !alive[p];
      }

    // Per-pass arrays, reused (no allocation per element in the loops).
    std::vector<Cell>                    cells;
    std::vector<std::array<int, dim + 1>> nbr;
    std::vector<double> measure, mean_edge, radius, cell_h, hp, obstacle_distance;
    std::vector<char>   keep, on_boundary, removed_now, in_obstacle;
    std::vector<int>    queue;

    const double inf = std::numeric_limits<double>::infinity();

    // α-shape (Section 3.1): classifies the Delaunay simplices.
    //  - h_p (local mean nodal spacing at particle p) = the smallest mean edge
    //    length of the simplices around p. The mean edge length of a simplex
    //    follows anisotropic stretching; taking the smallest around p ignores
    //    the long simplices that span a gap or a concavity, which would
    //    otherwise inflate h right where the α-shape must cut.
    //  - h_K = largest h_p over the vertices of K. The largest, not the mean:
    //    next to a refined region some vertices of a coarse simplex have a
    //    small h_p, and the mean would cut coarse material away; a simplex
    //    that spans a gap has *all* its vertices on the gap faces, so the
    //    largest still measures the spacing there.
    //  - K is removed if R_K > α h_K, or if it is a sliver, *and* it is
    //    connected to the outside through removed simplices (flood fill from
    //    the convex hull): the α-shape cuts the boundary in from outside and
    //    never opens spurious voids inside the material.
    // Sliver (Section 3.1): measure below the sliver factor times the regular
    // simplex with the same mean edge length. A shape test: it does not
    // depend on the neighbours, so refined regions are not slivers.
    // Measure, mean edge length and α-radius of one simplex of `cells`.
    auto simplex_geometry = [&](const auto &cell, double &m, double &mean_len, double &rad) {
      Simplex<dim> x;
      for (unsigned int v = 0; v <= dim; ++v)
        x[v] = work.positions[cell[v]];
      m          = std::abs(signed_measure<dim>(x));
      double len = 0;
      for (const auto &e : edges<dim>())
        len += x[e[0]].distance(x[e[1]]);
      mean_len = len / edges<dim>().size();
      rad      = P.alpha_radius == RemeshParameters::AlphaRadius::circumradius ? circumcenter_offset<dim>(x).norm() :
                                                                                 enclosing_radius<dim>(x);
    };
    auto is_sliver = [&](unsigned int c) {
      return measure[c] < P.sliver_factor * regular_measure<dim>(mean_edge[c]);
    };
    // 3D: slivers of the Delaunay triangulation are removed by edge removal
    // (no particle lost, see remove_slivers_by_edge_removal) before the
    // α-shape, among the simplices that pass the radius test (keep = 1):
    // material, not the gaps the α-shape must open. The per-cell arrays are
    // carried over to the new cells; hp is that of the Delaunay
    // triangulation. The α-shape then classifies the modified mesh.
    std::vector<int> cell_origin;
    auto flip_slivers = [&]() {
      if constexpr (dim == 3)
        {
          if (!P.sliver_edge_removal || !(P.sliver_factor > 0))
            return;
          const unsigned int n =
            remove_slivers_by_edge_removal(work.positions, cells, nbr, keep, cell_origin, P.sliver_factor);
          if (n > 0)
            {
              rep.flipped_sliver = n; // of the last pass
              const unsigned int  nc = cells.size();
              std::vector<double> m(nc), l(nc), r(nc), h(nc);
              for (unsigned int c = 0; c < nc; ++c)
                {
                  const int o = cell_origin[c];
                  if (o >= 0)
                    {
                      m[c] = measure[o], l[c] = mean_edge[o], r[c] = radius[o], h[c] = cell_h[o];
                      continue;
                    }
                  simplex_geometry(cells[c], m[c], l[c], r[c]);
                  h[c] = 0;
                  for (const unsigned int v : cells[c])
                    h[c] = std::max(h[c], hp[v]);
                }
              measure.swap(m);
              mean_edge.swap(l);
              radius.swap(r);
              cell_h.swap(h);
            }
        }
    };

    auto classify = [&]() {
      const auto t = std::chrono::steady_clock::now();
      dt.extract(cells, nbr);
      rep.seconds_delaunay += seconds_since(t);
      const auto         ta = std::chrono::steady_clock::now();
      const unsigned int nc0 = cells.size();
      measure.resize(nc0);
      mean_edge.resize(nc0);
      radius.resize(nc0);
      cell_h.resize(nc0);
      hp.assign(work.size(), inf);
      for (unsigned int c = 0; c < nc0; ++c)
        {
          simplex_geometry(cells[c], measure[c], mean_edge[c], radius[c]);
          for (const unsigned int v : cells[c])
            hp[v] = std::min(hp[v], mean_edge[c]);
        }
      for (unsigned int c = 0; c < nc0; ++c)
        {
          double h = 0;
          for (const unsigned int v : cells[c])
            h = std::max(h, hp[v]);
          cell_h[c] = h;
        }
      if constexpr (dim == 3)
        {
          keep.resize(nc0);
          for (unsigned int c = 0; c < nc0; ++c)
            keep[c] = radius[c] <= P.alpha * cell_h[c];
          flip_slivers();
        }
      auto fails = [&](unsigned int c) {
        return !(radius[c] <= P.alpha * cell_h[c]) || is_sliver(c);
      };
      const unsigned int nc = cells.size();
      keep.assign(nc, 1);
      queue.clear();
      // Simplices reaching into the obstacle are removed whatever their
      // size and seed the flood fill. Only simplices with a vertex within
      // two mean edges of the obstacle are tested (a distance per particle).
      unsigned int obstacle_removed = 0;
      in_obstacle.assign(nc, 0);
      if (obstacle)
        {
          obstacle_distance.resize(work.size());
          for (unsigned int p = 0; p < work.size(); ++p)
            obstacle_distance[p] = alive[p] ? obstacle(work.positions[p]) : inf;
          for (unsigned int c = 0; c < nc; ++c)
            {
              double nearest = inf;
              for (const unsigned int v : cells[c])
                nearest = std::min(nearest, obstacle_distance[v]);
              if (!(nearest < 2 * mean_edge[c]))
                continue;
              // Centroid and edge midpoints only: a particle that has
              // penetrated is the contact's business, not the α-shape's.
              const double limit = -P.obstacle_depth_factor * cell_h[c];
              bool         inside = false;
              Point<dim>   centroid;
              for (const unsigned int v : cells[c])
                centroid += work.positions[v] / double(dim + 1);
              inside = inside || obstacle(centroid) < limit;
              for (const auto &e : edges<dim>())
                if (!inside)
                  inside = obstacle(0.5 * (work.positions[cells[c][e[0]]] + work.positions[cells[c][e[1]]])) < limit;
              if (inside)
                {
                  keep[c]        = 0;
                  in_obstacle[c] = 1;
                  queue.push_back(c);
                  ++obstacle_removed;
                }
            }
        }
      rep.obstacle_removed_cells = obstacle_removed;
      for (unsigned int c = 0; c < nc; ++c)
        for (unsigned int i = 0; i <= dim; ++i)
          if (nbr[c][i] < 0 && keep[c] && fails(c))
            {
              keep[c] = 0;
              queue.push_back(c);
            }
      for (std::size_t k = 0; k < queue.size(); ++k)
        for (const int n : nbr[queue[k]])
          if (n >= 0 && keep[n] && fails(n))
            {
              keep[n] = 0;
              queue.push_back(n);
            }
      rep.alpha_removed_cells = queue.size();
      // Boundary particles: vertices of faces between a kept simplex and a
      // removed one or the outside.
      on_boundary.assign(work.size(), 0);
      for (unsigned int c = 0; c < nc; ++c)
        if (keep[c])
          for (unsigned int i = 0; i <= dim; ++i)
            if (nbr[c][i] < 0 || !keep[nbr[c][i]])
              for (unsigned int v = 0; v <= dim; ++v)
                if (v != i)
                  on_boundary[cells[c][v]] = 1;
      rep.seconds_alpha += seconds_since(ta);
    };

    // How much a particle is worth keeping: interior untagged < boundary
    // untagged < tagged (initial boundary, carries Dirichlet ids) < corners.
    auto protection = [&](unsigned int p) {
      return 2 * __builtin_popcountll(work.boundary_tags[p]) + (on_boundary[p] ? 1 : 0);
    };
    // Of two/several candidates the least protected goes; ties: the newest
    // (largest index), so that inserted particles go before original ones.
    auto pick_victim = [&](const unsigned int *v, unsigned int n) {
      unsigned int best = v[0];
      for (unsigned int k = 1; k < n; ++k)
        if (protection(v[k]) < protection(best) || (protection(v[k]) == protection(best) && v[k] > best))
          best = v[k];
      return best;
    };
    const int corner_protection = 4; // two or more tags: a corner, never removed

    // Quality control (Section 3.1): remove one node of every too short edge
    // and of every interior sliver, re-triangulate, repeat until clean. The
    // paper updates the mesh locally; we rebuild the Delaunay triangulation
    // of the survivors from scratch (O(N log N), a few passes at most) because
    // CGAL's vertex removal is not bit-reproducible between runs.
    auto quality_loop = [&]() {
      for (unsigned int iteration = 0; iteration < P.max_quality_iterations; ++iteration)
        {
          classify();
          ++rep.quality_iterations;
          removed_now.assign(work.size(), 0);
          std::vector<unsigned int> victims;
          for (unsigned int c = 0; c < cells.size(); ++c)
            if (keep[c])
              for (const auto &e : edges<dim>())
                {
                  const unsigned int a = cells[c][e[0]], b = cells[c][e[1]];
                  if (removed_now[a] || removed_now[b])
                    continue;
                  const double l = work.positions[a].distance(work.positions[b]);
                  if (l < P.critical_length_factor * 0.5 * (hp[a] + hp[b]))
                    {
                      const unsigned int pair[2] = {a, b};
                      const unsigned int v       = pick_victim(pair, 2);
                      if (protection(v) >= corner_protection)
                        continue;
                      removed_now[v] = 1;
                      victims.push_back(v);
                      ++rep.removed_short_edge;
                    }
                }
          for (unsigned int c = 0; c < cells.size(); ++c)
            if (keep[c] && is_sliver(c))
              {
                bool touched = false;
                for (const unsigned int v : cells[c])
                  touched |= bool(removed_now[v]);
                if (touched)
                  continue;
                const unsigned int v = pick_victim(cells[c].data(), dim + 1);
                if (protection(v) >= corner_protection)
                  continue;
                removed_now[v] = 1;
                victims.push_back(v);
                ++rep.removed_sliver;
              }
          if (victims.empty())
            return;
          const auto t = std::chrono::steady_clock::now();
          for (const unsigned int v : victims)
            alive[v] = 0;
          dt.build(work.positions, alive);
          rep.seconds_delaunay += seconds_since(t);
        }
      classify(); // leave a classification of the final triangulation
    };

    quality_loop();

    // Appends particles (tags: nullptr = untagged; nf values each),
    // triangulates again (a particle on top of another one is dropped as a
    // duplicate) and returns how many were added.
    auto insert_particles = [&](const std::vector<Point<dim>> &points, const std::vector<std::uint64_t> *tags,
                                const std::vector<double> &values) {
      const auto         t     = std::chrono::steady_clock::now();
      const unsigned int first = work.size();
      for (unsigned int k = 0; k < points.size(); ++k)
        work.add_particle(points[k], tags ? (*tags)[k] : 0, values.data() + std::size_t(k) * nf);
      alive.resize(work.size(), 1);
      dt.build(work.positions, alive);
      for (unsigned int q = first; q < work.size(); ++q)
        {
          alive[q] = dt.has(q);
          rep.removed_duplicate += !alive[q];
        }
      rep.inserted += work.size() - first;
      rep.seconds_delaunay += seconds_since(t);
      return work.size() - first;
    };

    // Material that grew (RemeshParameters::preserve_material): a simplex
    // the α test removes although its centroid lies inside the previous mesh
    // is material, not a gap. It grew because the flow stretched it, e.g. on
    // the back of the chip, where its neighbours are compressed and h_K is
    // small; removing it carved a pocket into the surface (−1.01% of the
    // area in one remesh, measured, doc/pfem.md). It gets a particle at its
    // centroid, with the fields interpolated there, and the triangulation is
    // made again. A weaker test, "one of its particles was interior to the
    // previous mesh", also caught simplices outside the material next to a
    // concave surface (the Delaunay star of a particle changes as the mesh
    // deforms) and filled them: +4 to +9% of the area within a few hundred
    // steps of cut2d.
    if (P.preserves_material(dim) && !input.previous_cells.empty())
      {
        const std::vector<unsigned int> &old_cells = input.previous_cells;
        AssertThrow(old_cells.size() % (dim + 1) == 0,
                    ExcMessage("Remesher: previous_cells holds " + std::to_string(old_cells.size()) +
                               " indices, not a multiple of dim+1"));
        const unsigned int n_old = old_cells.size() / (dim + 1);
        // Bounding boxes of the old cells, made at the first candidate (most
        // remeshes have none; the candidates are few).
        std::vector<std::array<Point<dim>, 2>> old_box;
        auto in_old_mesh = [&](const Point<dim> &p) {
          if (old_box.empty())
            {
              old_box.resize(n_old);
              for (unsigned int k = 0; k < n_old; ++k)
                {
                  old_box[k] = {input.positions[old_cells[k * (dim + 1)]], input.positions[old_cells[k * (dim + 1)]]};
                  for (unsigned int v = 1; v <= dim; ++v)
                    for (unsigned int d = 0; d < dim; ++d)
                      {
                        const double x   = input.positions[old_cells[k * (dim + 1) + v]][d];
                        old_box[k][0][d] = std::min(old_box[k][0][d], x);
                        old_box[k][1][d] = std::max(old_box[k][1][d], x);
                      }
                }
            }
          Simplex<dim> x;
          for (unsigned int k = 0; k < n_old; ++k)
            {
              bool in_box = true;
              for (unsigned int d = 0; d < dim && in_box; ++d)
                in_box = p[d] >= old_box[k][0][d] && p[d] <= old_box[k][1][d];
              if (!in_box)
                continue;
              for (unsigned int v = 0; v <= dim; ++v)
                x[v] = input.positions[old_cells[k * (dim + 1) + v]];
              const auto l = barycentric<dim>(x, p);
              if (*std::min_element(l.begin(), l.end()) >= -1e-12)
                return true;
            }
          return false;
        };
        std::vector<double> vals(nf);
        for (unsigned int pass = 0; pass < 3; ++pass)
          {
            std::vector<Point<dim>> new_points;
            std::vector<double>     new_values;
            for (unsigned int c = 0; c < cells.size(); ++c)
              {
                // Slivers carry no volume (e.g. three nearly collinear
                // particles of a flat surface, whose centroid lies on the
                // old boundary): they go as before.
                if (keep[c] || in_obstacle[c] || radius[c] <= P.alpha * cell_h[c] || is_sliver(c))
                  continue;
                Point<dim> p;
                for (const unsigned int v : cells[c])
                  p += work.positions[v] / double(dim + 1);
                if (!in_old_mesh(p))
                  continue;
                std::fill(vals.begin(), vals.end(), 0.0);
                for (const unsigned int v : cells[c])
                  for (unsigned int f = 0; f < nf; ++f)
                    vals[f] += work.field(v, f) / double(dim + 1);
                new_points.push_back(p);
                new_values.insert(new_values.end(), vals.begin(), vals.end());
              }
            if (new_points.empty())
              break;
            rep.inserted_preserving += insert_particles(new_points, nullptr, new_values);
            quality_loop();
          }
      }

    // Refinement and coarsening by equidistribution of the plastic power
    // (Section 3.2): P_K = ∫_K σ_y ξ̇ dV with the P1 nodal density.
    if (P.adaptive_refinement && plastic_power_field < nf && !cells.empty())
      {
        const unsigned int    nc = cells.size();
        std::vector<double>   power(nc);
        for (unsigned int c = 0; c < nc; ++c)
          {
            double s = 0;
            for (const unsigned int v : cells[c])
              s += work.field(v, plastic_power_field);
            power[c] = measure[c] * s / (dim + 1);
          }

        // Boundary edges (sorted keys), for the longest-edge rule.
        using Edge = std::pair<unsigned int, unsigned int>;
        std::vector<Edge> boundary_edges;
        if (P.insertion_rule == RemeshParameters::InsertionRule::longest_edge)
          for (unsigned int c = 0; c < nc; ++c)
            if (keep[c])
              for (unsigned int i = 0; i <= dim; ++i)
                if (nbr[c][i] < 0 || !keep[nbr[c][i]])
                  for (const auto &e : edges<dim>())
                    if (e[0] != i && e[1] != i)
                      boundary_edges.emplace_back(std::min(cells[c][e[0]], cells[c][e[1]]),
                                                  std::max(cells[c][e[0]], cells[c][e[1]]));
        std::sort(boundary_edges.begin(), boundary_edges.end());
        boundary_edges.erase(std::unique(boundary_edges.begin(), boundary_edges.end()), boundary_edges.end());

        std::vector<Point<dim>>    new_points;
        std::vector<std::uint64_t> new_tags;
        std::vector<double>        new_values;
        std::vector<Edge>          split_edges;
        std::vector<double>        vals(nf);
        Simplex<dim>               x;
        for (unsigned int c = 0; c < nc; ++c)
          {
            if (!keep[c] || !(power[c] > P.refinement_tolerance) || !(mean_edge[c] > P.min_element_size))
              continue;
            for (unsigned int v = 0; v <= dim; ++v)
              x[v] = work.positions[cells[c][v]];
            std::array<double, dim + 1> w;
            w.fill(1.0 / (dim + 1));
            Point<dim>    p;
            std::uint64_t tags = 0;
            if (P.insertion_rule == RemeshParameters::InsertionRule::longest_edge)
              {
                unsigned int best = 0;
                double       lmax = -1;
                for (unsigned int k = 0; k < edges<dim>().size(); ++k)
                  {
                    const double l = x[edges<dim>()[k][0]].distance(x[edges<dim>()[k][1]]);
                    if (l > lmax)
                      lmax = l, best = k;
                  }
                const unsigned int a = cells[c][edges<dim>()[best][0]], b = cells[c][edges<dim>()[best][1]];
                const Edge         key(std::min(a, b), std::max(a, b));
                split_edges.push_back(key);
                continue; // handled below, once per edge
              }
            // A simplex on the boundary gets its particle at the centroid of
            // its largest boundary face: on the surface, with the tags all
            // face vertices share. An interior particle right under a coarse
            // surface would leave flat caps between them that the α-shape
            // removes; refining the surface with the volume avoids that.
            int          face = -1;
            double       face_measure = -1;
            for (unsigned int i = 0; i <= dim; ++i)
              if (nbr[c][i] < 0 || !keep[nbr[c][i]])
                {
                  double fm;
                  if constexpr (dim == 2)
                    fm = x[(i + 1) % 3].distance(x[(i + 2) % 3]);
                  else
                    {
                      std::array<Point<3>, 3> t;
                      unsigned int            k = 0;
                      for (unsigned int v = 0; v < 4; ++v)
                        if (v != i)
                          t[k++] = x[v];
                      fm = cross_product_3d(t[1] - t[0], t[2] - t[0]).norm();
                    }
                  if (fm > face_measure)
                    face_measure = fm, face = i;
                }
            if (face >= 0)
              {
                tags = ~std::uint64_t(0);
                for (unsigned int v = 0; v <= dim; ++v)
                  {
                    w[v] = (int(v) == face) ? 0.0 : 1.0 / dim;
                    if (int(v) != face)
                      tags &= work.boundary_tags[cells[c][v]];
                  }
              }
            else if (P.insertion_rule == RemeshParameters::InsertionRule::circumcenter)
              {
                const Point<dim> cc = x[0] + circumcenter_offset<dim>(x);
                const auto       l  = barycentric<dim>(x, cc);
                if (*std::min_element(l.begin(), l.end()) >= 0)
                  w = l;
              }
            for (unsigned int v = 0; v <= dim; ++v)
              p += w[v] * x[v];
            std::fill(vals.begin(), vals.end(), 0.0);
            for (unsigned int v = 0; v <= dim; ++v)
              for (unsigned int f = 0; f < nf; ++f)
                vals[f] += w[v] * work.field(cells[c][v], f);
            new_points.push_back(p);
            new_tags.push_back(tags);
            new_values.insert(new_values.end(), vals.begin(), vals.end());
          }
        std::sort(split_edges.begin(), split_edges.end());
        split_edges.erase(std::unique(split_edges.begin(), split_edges.end()), split_edges.end());
        for (const auto &[a, b] : split_edges)
          {
            new_points.push_back(Point<dim>(0.5 * (work.positions[a] + work.positions[b])));
            // On the surface for a boundary edge: the new particle inherits
            // the tags both ends share, so the boundary ids stay put.
            new_tags.push_back(std::binary_search(boundary_edges.begin(), boundary_edges.end(), Edge(a, b)) ?
                                 (work.boundary_tags[a] & work.boundary_tags[b]) :
                                 0);
            for (unsigned int f = 0; f < nf; ++f)
              new_values.push_back(0.5 * (work.field(a, f) + work.field(b, f)));
          }

        // Coarsening: an interior, untagged particle all of whose simplices
        // carry P_K < factor·TOL and are small enough that merging them
        // (size ~ doubles) stays below the maximum size. Independent set: no
        // two neighbours go in the same pass.
        std::vector<unsigned int> coarsen;
        if (P.coarsening_factor > 0)
          {
            const unsigned int        n = work.size();
            std::vector<unsigned int> start(n + 1, 0), patch;
            for (unsigned int c = 0; c < nc; ++c)
              if (keep[c])
                for (const unsigned int v : cells[c])
                  ++start[v + 1];
            for (unsigned int v = 0; v < n; ++v)
              start[v + 1] += start[v];
            patch.resize(start[n]);
            std::vector<unsigned int> fill(start.begin(), start.end() - 1);
            for (unsigned int c = 0; c < nc; ++c)
              if (keep[c])
                for (const unsigned int v : cells[c])
                  patch[fill[v]++] = c;
            std::vector<char> locked(n, 0);
            for (unsigned int c = 0; c < nc; ++c)
              if (keep[c] && power[c] > P.refinement_tolerance)
                for (const unsigned int v : cells[c])
                  locked[v] = 1;
            for (unsigned int v = 0; v < n; ++v)
              {
                if (!alive[v] || locked[v] || on_boundary[v] || work.boundary_tags[v] != 0 ||
                    start[v] == start[v + 1])
                  continue;
                bool ok = true;
                for (unsigned int k = start[v]; k < start[v + 1] && ok; ++k)
                  ok = power[patch[k]] < P.coarsening_factor * P.refinement_tolerance &&
                       2.0 * mean_edge[patch[k]] <= P.max_element_size;
                if (!ok)
                  continue;
                coarsen.push_back(v);
                for (unsigned int k = start[v]; k < start[v + 1]; ++k)
                  for (const unsigned int u : cells[patch[k]])
                    locked[u] = 1;
              }
          }

        if (!new_points.empty() || !coarsen.empty())
          {
            for (const unsigned int v : coarsen)
              alive[v] = 0;
            rep.removed_coarsening = coarsen.size();
            insert_particles(new_points, &new_tags, new_values);
            quality_loop();
          }
      }

    // Bodies: connected components of the kept simplices through faces; they
    // detect a chip that separates (Section 3.1).
    const unsigned int        nc = cells.size();
    std::vector<unsigned int> body(nc, numbers::invalid_unsigned_int);
    std::vector<unsigned int> body_size;
    for (unsigned int c0 = 0; c0 < nc; ++c0)
      if (keep[c0] && body[c0] == numbers::invalid_unsigned_int)
        {
          const unsigned int b = body_size.size();
          queue.assign(1, c0);
          body[c0] = b;
          for (std::size_t k = 0; k < queue.size(); ++k)
            for (const int n : nbr[queue[k]])
              if (n >= 0 && keep[n] && body[n] == numbers::invalid_unsigned_int)
                {
                  body[n] = b;
                  queue.push_back(n);
                }
          body_size.push_back(queue.size());
        }
    // Drop bodies that are too small; renumber the rest.
    std::vector<unsigned int> body_id(body_size.size(), numbers::invalid_unsigned_int);
    unsigned int              n_bodies = 0;
    for (unsigned int b = 0; b < body_size.size(); ++b)
      if (body_size[b] >= P.min_cells_per_body)
        body_id[b] = n_bodies++;
    std::vector<char> used(work.size(), 0), in_dropped_body(work.size(), 0);
    for (unsigned int c = 0; c < nc; ++c)
      if (keep[c])
        {
          if (body_id[body[c]] == numbers::invalid_unsigned_int)
            {
              keep[c] = 0;
              for (const unsigned int v : cells[c])
                in_dropped_body[v] = 1;
              continue;
            }
          for (const unsigned int v : cells[c])
            used[v] = 1;
        }
    rep.bodies = n_bodies;
    if (std::getenv("PFEM_CUT_REMESH_DEBUG") && body_size.size() > 1)
      for (unsigned int b = 0; b < body_size.size(); ++b)
        {
          Point<dim> lo, hi;
          bool first = true;
          for (unsigned int c = 0; c < nc; ++c)
            if (body[c] == b)
              for (const unsigned int v : cells[c])
                for (unsigned int d = 0; d < dim; ++d)
                  {
                    if (first || work.positions[v][d] < lo[d]) lo[d] = work.positions[v][d];
                    if (first || work.positions[v][d] > hi[d]) hi[d] = work.positions[v][d];
                    if (d == dim - 1) first = false;
                  }
          std::fprintf(stderr, "  body %u: %u cells, box (%g %g %g)-(%g %g %g)\n", b, body_size[b], lo[0], lo[1],
                       dim == 3 ? lo[dim - 1] : 0.0, hi[0], hi[1], dim == 3 ? hi[dim - 1] : 0.0);
        }

    // New cloud: survivors in their old order, then the inserted particles.
    std::vector<unsigned int> new_index(work.size(), numbers::invalid_unsigned_int);
    ParticleCloud<dim>       &out = result.cloud;
    out                            = ParticleCloud<dim>(work.field_names());
    for (unsigned int p = 0; p < work.size(); ++p)
      if (used[p])
        {
          new_index[p] = out.add_particle(work.positions[p], work.boundary_tags[p], work.fields_of(p));
          result.source.push_back(p < input.size() ? p : numbers::invalid_unsigned_int);
        }
      else if (alive[p])
        {
          // In no kept simplex: isolated by the α-shape, or in a dropped body.
          if (in_dropped_body[p])
            ++rep.removed_small_body;
          else
            ++rep.removed_isolated;
        }
    rep.particles_out = out.size();

    SimplexMesh<dim> &mesh = result.mesh;
    mesh.vertices          = out.positions;
    mesh.cells.reserve(nc);
    result.cell_body.reserve(nc);
    for (unsigned int c = 0; c < nc; ++c)
      if (keep[c])
        {
          Cell cell;
          for (unsigned int v = 0; v <= dim; ++v)
            cell[v] = new_index[cells[c][v]];
          mesh.cells.push_back(cell);
          result.cell_body.push_back(body_id[body[c]]);
        }
    mesh.orient_positively();
    mesh.boundary_faces = boundary_faces_of(mesh);
    for (auto &face : mesh.boundary_faces)
      {
        std::uint64_t common = ~std::uint64_t(0);
        for (const unsigned int v : face.vertices)
          common &= out.boundary_tags[v];
        face.id = face_boundary_id(common, P.free_surface_id);
      }
    if constexpr (dim == 3)
      resolve_ambiguous_face_ids(mesh, out.boundary_tags);
    rep.cells          = mesh.cells.size();
    rep.boundary_faces = mesh.boundary_faces.size();
    rep.delaunay_cells = nc;

    // Checks: never let an empty, inverted or zero-measure mesh through, and
    // never run on silently after losing material.
    rep.measure_after    = 0;
    rep.min_cell_measure = inf;
    for (unsigned int c = 0; c < mesh.cells.size(); ++c)
      {
        const double m = mesh.cell_measure(c);
        rep.measure_after += m;
        rep.min_cell_measure = std::min(rep.min_cell_measure, m);
      }
    std::ostringstream why;
    if (mesh.cells.empty())
      why << "no simplex left (all particles collinear/coplanar, or Remeshing/Alpha too small)";
    else if (!(rep.min_cell_measure > 0))
      why << "a cell of measure " << rep.min_cell_measure << " would reach deal.II";
    if (measure_before > 0)
      {
        rep.relative_change = rep.measure_after / measure_before - 1.0;
        if (why.str().empty() && !(std::abs(rep.relative_change) <= P.max_measure_change))
          why << "the area/volume changed by " << 100 * rep.relative_change << "% (" << measure_before << " -> "
              << rep.measure_after << "), more than Remeshing/Maximum volume loss fraction = "
              << P.max_measure_change << "; Remeshing/Alpha (" << P.alpha << ") may be too small";
      }
    // Fewer bodies: lost, if particles were dropped with their cells (the
    // α-shape or the small-body rule removed a body), else merged (a
    // separated fragment touched its body again and the Delaunay joined
    // them, PFEM's contact between bodies; the measure check above bounds
    // the gap filled). cut2d with TOL refinement at 0.1 mm: a 3-cell
    // fragment of the entry corner rejoined the workpiece at step 120.
    if (why.str().empty() && bodies_before > 0 && n_bodies < bodies_before)
      {
        if (rep.removed_isolated + rep.removed_small_body > 0)
          why << "a body was lost: " << bodies_before << " before, " << n_bodies << " after ("
              << rep.removed_isolated << " particles isolated by the alpha-shape, " << rep.removed_small_body
              << " in bodies below Remeshing/Minimum cells per body)";
        else
          rep.bodies_merged = bodies_before - n_bodies;
      }
    rep.success = why.str().empty();
    rep.message = why.str();
    rep.seconds_total = seconds_since(t_start);
    if (std::getenv("PFEM_CUT_REMESH_DEBUG"))
      std::fprintf(stderr, "%s\n", rep.summary().c_str());
    return result;
  }

  template <int dim>
  unsigned int
  count_bodies(const SimplexMesh<dim> &mesh)
  {
    // Union–find over cells, joined through shared faces (sorted face keys).
    const unsigned int nc = mesh.cells.size();
    std::vector<unsigned int> parent(nc);
    std::iota(parent.begin(), parent.end(), 0u);
    auto find = [&](unsigned int a) {
      while (parent[a] != a)
        a = parent[a] = parent[parent[a]];
      return a;
    };
    std::vector<std::pair<std::array<unsigned int, dim>, unsigned int>> faces;
    faces.reserve(std::size_t(nc) * (dim + 1));
    for (unsigned int c = 0; c < nc; ++c)
      for (unsigned int skip = 0; skip <= dim; ++skip)
        {
          std::array<unsigned int, dim> f;
          unsigned int                  k = 0;
          for (unsigned int v = 0; v <= dim; ++v)
            if (v != skip)
              f[k++] = mesh.cells[c][v];
          std::sort(f.begin(), f.end());
          faces.emplace_back(f, c);
        }
    std::sort(faces.begin(), faces.end());
    for (std::size_t i = 0; i + 1 < faces.size(); ++i)
      if (faces[i].first == faces[i + 1].first)
        parent[find(faces[i].second)] = find(faces[i + 1].second);
    unsigned int n = 0;
    for (unsigned int c = 0; c < nc; ++c)
      n += (find(c) == c);
    return n;
  }

  template class Remesher<2>;
  template class Remesher<3>;
  template struct RemeshResult<2>;
  template struct RemeshResult<3>;
  template unsigned int count_bodies(const SimplexMesh<2> &);
  template unsigned int count_bodies(const SimplexMesh<3> &);
} // namespace pfem_cut
