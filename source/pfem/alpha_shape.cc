// The α-shape (Section 3.1) with the obstacle test (doc/pfem.md).
#include <pfem_cut/pfem/alpha_shape.h>
#include <pfem_cut/pfem/sliver_edge_removal.h>

#include <algorithm>
#include <numeric>
#include <limits>

namespace pfem_cut::remeshing
{
  namespace
  {
    constexpr double infinity = std::numeric_limits<double>::infinity();

    /// Measure, mean edge length and α radius of one simplex.
    template <int dim>
    void
    simplex_geometry(const RemeshState<dim> &s, const typename RemeshState<dim>::Cell &cell, double &measure,
                     double &mean_edge, double &radius)
    {
      const Simplex<dim> x = s.simplex(cell);
      measure              = std::abs(signed_measure<dim>(x));
      double length        = 0;
      for (const auto &e : edges<dim>())
        length += x[e[0]].distance(x[e[1]]);
      mean_edge = length / edges<dim>().size();
      radius    = s.parameters.alpha_radius == RemeshParameters::AlphaRadius::circumradius ?
                    circumcenter_offset<dim>(x).norm() :
                    enclosing_radius<dim>(x);
    }

    template <int dim>
    double
    largest_node_h(const RemeshState<dim> &s, const typename RemeshState<dim>::Cell &cell)
    {
      double h = 0;
      for (const unsigned int v : cell)
        h = std::max(h, s.node_h[v]);
      return h;
    }

    /// Geometry of every simplex, h_p of every particle, h_K of every simplex.
    template <int dim>
    void
    compute_cell_geometry(RemeshState<dim> &s)
    {
      const unsigned int nc = s.cells.size();
      s.measure.resize(nc);
      s.mean_edge.resize(nc);
      s.radius.resize(nc);
      s.cell_h.resize(nc);
      s.node_h.assign(s.cloud.size(), infinity);
      for (unsigned int c = 0; c < nc; ++c)
        {
          simplex_geometry(s, s.cells[c], s.measure[c], s.mean_edge[c], s.radius[c]);
          for (const unsigned int v : s.cells[c])
            s.node_h[v] = std::min(s.node_h[v], s.mean_edge[c]);
        }
      for (unsigned int c = 0; c < nc; ++c)
        s.cell_h[c] = largest_node_h(s, s.cells[c]);
    }

    /// 3D: edge removal of the slivers among the simplices that pass the
    /// radius test (material, not the gaps the α-shape must open). The
    /// per-cell arrays are carried over to the new cells; h_p is that of the
    /// Delaunay triangulation.
    void
    flip_slivers(RemeshState<3> &s)
    {
      const auto &P = s.parameters;
      s.report.flipped_sliver = 0;
      if (!P.sliver_edge_removal || !(P.sliver_factor > 0))
        return;
      const unsigned int n0 = s.cells.size();
      s.keep.resize(n0);
      for (unsigned int c = 0; c < n0; ++c)
        s.keep[c] = s.passes_radius_test(c);
      std::vector<int>   origin;
      const unsigned int n =
        remove_slivers_by_edge_removal(s.cloud.positions, s.cells, s.nbr, s.keep, origin, P.sliver_factor);
      s.report.flipped_sliver = n;
      if (n == 0)
        return;
      const unsigned int  nc = s.cells.size();
      std::vector<double> m(nc), l(nc), r(nc), h(nc);
      for (unsigned int c = 0; c < nc; ++c)
        if (const int o = origin[c]; o >= 0)
          m[c] = s.measure[o], l[c] = s.mean_edge[o], r[c] = s.radius[o], h[c] = s.cell_h[o];
        else
          {
            simplex_geometry(s, s.cells[c], m[c], l[c], r[c]);
            h[c] = largest_node_h(s, s.cells[c]);
          }
      s.measure.swap(m);
      s.mean_edge.swap(l);
      s.radius.swap(r);
      s.cell_h.swap(h);
    }

    /// Whether the centroid or an edge midpoint of simplex c lies deeper
    /// than obstacle_depth_factor·h_K inside the obstacle. Centroid and
    /// edge midpoints only: a particle that has penetrated is the contact's
    /// business, not the α-shape's.
    template <int dim>
    bool
    reaches_into_obstacle(const RemeshState<dim> &s, unsigned int c)
    {
      const auto  &x     = s.cloud.positions;
      const auto  &cell  = s.cells[c];
      const double limit = -s.parameters.obstacle_depth_factor * s.cell_h[c];
      bool         inside = s.obstacle(s.centroid(cell)) < limit;
      for (const auto &e : edges<dim>())
        if (!inside)
          inside = s.obstacle(0.5 * (x[cell[e[0]]] + x[cell[e[1]]])) < limit;
      return inside;
    }

    /// Removes the simplices reaching into the obstacle and puts them in
    /// `queue` (seeds of the flood fill). Only simplices with a vertex
    /// within two mean edges of the obstacle are tested (a distance per
    /// particle).
    template <int dim>
    void
    remove_obstacle_cells(RemeshState<dim> &s, std::vector<int> &queue)
    {
      const unsigned int nc = s.cells.size();
      s.in_obstacle.assign(nc, 0);
      s.report.obstacle_removed_cells = 0;
      if (!s.obstacle)
        return;
      std::vector<double> distance(s.cloud.size());
      for (unsigned int p = 0; p < s.cloud.size(); ++p)
        distance[p] = s.alive[p] ? s.obstacle(s.cloud.positions[p]) : infinity;
      for (unsigned int c = 0; c < nc; ++c)
        {
          double nearest = infinity;
          for (const unsigned int v : s.cells[c])
            nearest = std::min(nearest, distance[v]);
          if (nearest < 2 * s.mean_edge[c] && reaches_into_obstacle(s, c))
            {
              s.keep[c]        = 0;
              s.in_obstacle[c] = 1;
              queue.push_back(c);
              ++s.report.obstacle_removed_cells;
            }
        }
    }

    /// Flood fill from the convex hull (and the obstacle cells in `queue`)
    /// through the simplices that fail the radius or the sliver test.
    template <int dim>
    void
    carve_from_outside(RemeshState<dim> &s, std::vector<int> &queue)
    {
      auto fails = [&](unsigned int c) { return !s.passes_radius_test(c) || s.is_sliver(c); };
      for (unsigned int c = 0; c < s.cells.size(); ++c)
        for (unsigned int i = 0; i <= dim; ++i)
          if (s.nbr[c][i] < 0 && s.keep[c] && fails(c))
            {
              s.keep[c] = 0;
              queue.push_back(c);
            }
      for (std::size_t k = 0; k < queue.size(); ++k)
        for (const int n : s.nbr[queue[k]])
          if (n >= 0 && s.keep[n] && fails(n))
            {
              s.keep[n] = 0;
              queue.push_back(n);
            }
      s.report.alpha_removed_cells = queue.size();
    }

    /// The gap rule (RemeshParameters::keep_gaps_open): a kept simplex that
    /// is not a previous cell and whose centroid lies outside the previous
    /// mesh fills a gap between surfaces; it goes. The α-shape alone joins
    /// two surfaces whenever a simplex spanning the gap has R ≤ αh, i.e.
    /// for gaps up to about 2αh (an isosceles simplex of base h and height
    /// w has R = (w² + h²/4)/2w), and h_K at a coarse/fine interface is
    /// the coarse spacing: the notch between a refined chip and a coarse
    /// workpiece surface filled with 1.3% of the area in one remesh.
    template <int dim>
    void
    remove_gap_cells(RemeshState<dim> &s)
    {
      s.report.gap_removed_cells = 0;
      if (!s.parameters.keep_gaps_open || !s.previous)
        return;
      const unsigned int n_old = s.input.size();
      for (unsigned int c = 0; c < s.cells.size(); ++c)
        {
          if (!s.keep[c])
            continue;
          const auto &cell = s.cells[c];
          bool        old  = true;
          for (const unsigned int v : cell)
            old = old && v < n_old;
          if (old && s.previous->has_cell(cell))
            continue;
          if (!s.previous->contains(s.centroid(cell)))
            {
              s.keep[c] = 0;
              ++s.report.gap_removed_cells;
            }
        }
    }

    /// The pinch rule (2D, RemeshParameters::separate_pinches): a
    /// boundary vertex whose kept cells form two or more fans (cells joined
    /// through edges at the vertex) is a pinch, where two surfaces touch at
    /// one particle: a curled chip that met the workpiece surface, welded to
    /// it at that particle. The welded particle drags both surfaces along
    /// and makes the boundary non-manifold, so that self-contact cannot tell
    /// its two surfaces apart. The fans other than the one with the most
    /// previous cells (ties: the largest area) are removed, so the surfaces
    /// separate and meet in contact instead (doc/pfem.md, step 5, "Pinches"). Measured
    /// on cut2d at 0.075 mm with TOL refinement (jitter seed 1): a pinch at
    /// the tip of the slit between the curled chip and the surface, ±4 GPa
    /// of pressure at its two particles, and Newton stalled there at the
    /// minimum Δt.
    template <int dim>
    void
    separate_pinches(RemeshState<dim> &s)
    {
      s.report.pinch_removed_cells = 0;
      if (dim != 2 || !s.parameters.separate_pinches)
        return;
      const unsigned int n_old = s.input.size();
      const auto         is_previous = [&](unsigned int c) {
        for (const unsigned int v : s.cells[c])
          if (v >= n_old)
            return false;
        return s.previous && s.previous->has_cell(s.cells[c]);
      };
      // Removing a fan can pinch one of its other vertices: a few passes.
      for (unsigned int pass = 0; pass < 4; ++pass)
        {
          // Boundary edges per vertex; more than two: a pinch.
          std::vector<unsigned int> boundary_edges(s.cloud.size(), 0);
          for (unsigned int c = 0; c < s.cells.size(); ++c)
            if (s.keep[c])
              for (unsigned int i = 0; i <= dim; ++i)
                if (s.is_boundary_face(c, i))
                  for (unsigned int k = 0; k <= dim; ++k)
                    if (k != i)
                      ++boundary_edges[s.cells[c][k]];
          std::vector<std::vector<unsigned int>> star(s.cloud.size());
          for (unsigned int c = 0; c < s.cells.size(); ++c)
            if (s.keep[c])
              for (const unsigned int v : s.cells[c])
                if (boundary_edges[v] > 2)
                  star[v].push_back(c);
          unsigned int removed = 0;
          for (unsigned int v = 0; v < s.cloud.size(); ++v)
            {
              if (star[v].size() < 2)
                continue;
              // Fans: the cells of v's star joined through faces at v.
              std::vector<unsigned int> fan(star[v].size());
              std::iota(fan.begin(), fan.end(), 0u);
              const auto root = [&](unsigned int k) {
                while (fan[k] != k)
                  k = fan[k] = fan[fan[k]];
                return k;
              };
              for (unsigned int a = 0; a < star[v].size(); ++a)
                for (unsigned int i = 0; i <= dim; ++i)
                  {
                    const int n = s.nbr[star[v][a]][i];
                    if (s.cells[star[v][a]][i] == v || n < 0 || !s.keep[n])
                      continue;
                    const auto b = std::find(star[v].begin(), star[v].end(), unsigned(n)) - star[v].begin();
                    if (b < long(star[v].size()))
                      fan[root(a)] = root(b);
                  }
              // The fan to keep: most previous cells, then largest area.
              std::vector<std::pair<unsigned int, double>> weight(star[v].size(), {0u, 0.0});
              for (unsigned int a = 0; a < star[v].size(); ++a)
                {
                  weight[root(a)].first += is_previous(star[v][a]);
                  weight[root(a)].second += s.measure[star[v][a]];
                }
              unsigned int keep_root = root(0), n_fans = 0;
              for (unsigned int a = 0; a < star[v].size(); ++a)
                if (root(a) == a)
                  {
                    ++n_fans;
                    if (weight[a] > weight[keep_root])
                      keep_root = a;
                  }
              if (n_fans < 2)
                continue;
              for (unsigned int a = 0; a < star[v].size(); ++a)
                if (root(a) != keep_root && s.keep[star[v][a]])
                  {
                    s.keep[star[v][a]] = 0;
                    ++removed;
                  }
            }
          s.report.pinch_removed_cells += removed;
          if (removed == 0)
            break;
        }
    }

    /// Boundary particles: vertices of faces between a kept simplex and a
    /// removed one or the outside.
    template <int dim>
    void
    mark_boundary_particles(RemeshState<dim> &s)
    {
      s.on_boundary.assign(s.cloud.size(), 0);
      for (unsigned int c = 0; c < s.cells.size(); ++c)
        if (s.keep[c])
          for (unsigned int i = 0; i <= dim; ++i)
            if (s.is_boundary_face(c, i))
              for (unsigned int v = 0; v <= dim; ++v)
                if (v != i)
                  s.on_boundary[s.cells[c][v]] = 1;
    }
  } // namespace

  template <int dim>
  void
  classify_simplices(RemeshState<dim> &s)
  {
    const auto t = Clock::now();
    s.delaunay.extract(s.cells, s.nbr);
    s.report.seconds_delaunay += seconds_since(t);
    const auto ta = Clock::now();
    compute_cell_geometry(s);
    if constexpr (dim == 3)
      flip_slivers(s);
    s.keep.assign(s.cells.size(), 1);
    std::vector<int> queue;
    remove_obstacle_cells(s, queue);
    carve_from_outside(s, queue);
    remove_gap_cells(s);
    separate_pinches(s);
    mark_boundary_particles(s);
    s.report.seconds_alpha += seconds_since(ta);
  }

  template void classify_simplices(RemeshState<2> &);
  template void classify_simplices(RemeshState<3> &);
} // namespace pfem_cut::remeshing
