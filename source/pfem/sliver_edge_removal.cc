// 3D sliver removal by edge removal (doc/pfem.md; complements the node
// removal of Section 3.1).
#include <deal.II/base/types.h>

#include <pfem_cut/pfem/face_adjacency.h>
#include <pfem_cut/pfem/simplex_geometry.h>
#include <pfem_cut/pfem/sliver_edge_removal.h>

#include <algorithm>
#include <limits>
#include <numeric>
#include <utility>

namespace pfem_cut::remeshing
{
  namespace
  {
    constexpr unsigned int max_ring = 8;
    constexpr double       infinity = std::numeric_limits<double>::infinity();

    using Tet = std::array<unsigned int, 4>;

    /// The edge (a, b) of a tetrahedron and the ring of vertices r_i and
    /// tetrahedra (a, b, r_i, r_{i+1}) around it.
    struct EdgeRing
    {
      unsigned int                       a = 0, b = 0, size = 0;
      std::array<unsigned int, max_ring> vertex;
      std::array<int, max_ring>          cell;
    };

    /// One call of remove_slivers_by_edge_removal: finds the flips (in
    /// index order), then replaces the tetrahedra. The work arrays are
    /// members, reused for every candidate edge.
    class SliverFlipper
    {
    public:
      SliverFlipper(const std::vector<Point<3>> &x, const std::vector<Tet> &cells,
                    const std::vector<std::array<int, 4>> &nbr, const std::vector<char> &keep, double sliver_factor)
        : x(x), cells(cells), nbr(nbr), keep(keep), sliver_factor(sliver_factor), changed(cells.size(), 0)
      {}

      /// Flips every sliver it can; returns how many.
      unsigned int
      find_flips()
      {
        unsigned int fixed = 0;
        for (unsigned int c = 0; c < cells.size(); ++c)
          if (keep[c] && !changed[c] && quality(c) < sliver_factor && flip(c))
            ++fixed;
        return fixed;
      }

      /// The cells that were not changed (in order), then the new ones.
      void
      replace_cells(std::vector<Tet> &out, std::vector<char> &out_keep, std::vector<int> &origin) const
      {
        origin.clear();
        for (unsigned int c = 0; c < cells.size(); ++c)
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
      }

    private:
      double
      quality(unsigned int c) const
      {
        const auto &v = cells[c];
        return std::abs(tet_quality(x[v[0]], x[v[1]], x[v[2]], x[v[3]]));
      }

      unsigned int
      position_of(unsigned int c, unsigned int vertex) const
      {
        for (unsigned int i = 0; i < 4; ++i)
          if (cells[c][i] == vertex)
            return i;
        return 4u;
      }

      /// Tries the six edges of sliver c; applies the best flip if its worst
      /// new tetrahedron is no sliver.
      bool
      flip(unsigned int c)
      {
        double best_q = -infinity;
        best_plan.clear();
        best_cells.clear();
        for (const auto &e : edges<3>())
          {
            if (!walk_ring(c, e, ring))
              continue;
            const double old_q = orient_ring(ring);
            const double q     = triangulate_ring(ring);
            if (!(q > best_q) || !(q > old_q))
              continue;
            collect_tets(ring, plan);
            best_q    = q;
            best_plan = plan;
            best_cells.assign(ring.cell.begin(), ring.cell.begin() + ring.size);
          }
        if (best_plan.empty() || !(best_q >= sliver_factor))
          return false;
        for (const int rc : best_cells)
          changed[rc] = 1;
        added.insert(added.end(), best_plan.begin(), best_plan.end());
        return true;
      }

      /// Walks around the edge e of tet c across the face opposite the
      /// previous ring vertex, which contains a, b and the next one. False
      /// if the ring is open, too long, or meets a removed or changed tet.
      bool
      walk_ring(unsigned int c, const std::array<unsigned int, 2> &e, EdgeRing &r) const
      {
        r.a = cells[c][e[0]];
        r.b = cells[c][e[1]];
        unsigned int o[2], k = 0;
        for (unsigned int i = 0; i < 4; ++i)
          if (i != e[0] && i != e[1])
            o[k++] = i;
        unsigned int m = 0;
        r.vertex[m]    = cells[c][o[0]];
        r.cell[m]      = c;
        ++m;
        r.vertex[m]       = cells[c][o[1]];
        unsigned int prev = r.vertex[0], next = r.vertex[1];
        int          cur  = c;
        while (true)
          {
            const int n = nbr[cur][position_of(cur, prev)];
            if (n < 0 || !keep[n] || changed[n] || n == int(c) || m + 1 > max_ring)
              return false;
            unsigned int w = numbers::invalid_unsigned_int;
            for (const unsigned int v : cells[n])
              if (v != r.a && v != r.b && v != next)
                w = v;
            r.cell[m] = n;
            ++m;
            if (w == r.vertex[0])
              break; // closed: m cells, m vertices
            if (m >= max_ring)
              return false;
            r.vertex[m] = w;
            prev        = next;
            next        = w;
            cur         = n;
          }
        r.size = m;
        return m >= 3;
      }

      /// Orients the ring positively about a → b; returns the worst quality
      /// of the tets around the edge.
      double
      orient_ring(EdgeRing &r) const
      {
        const unsigned int m     = r.size;
        double             total = 0, old_q = infinity;
        for (unsigned int i = 0; i < m; ++i)
          {
            total += scalar_product(x[r.b] - x[r.a],
                                    cross_product_3d(x[r.vertex[i]] - x[r.a], x[r.vertex[(i + 1) % m]] - x[r.a]));
            old_q = std::min(old_q, quality(r.cell[i]));
          }
        if (total < 0)
          std::swap(r.a, r.b);
        return old_q;
      }

      /// The triangulation of the ring polygon that maximises the worst
      /// quality of its tets (Q: the best worst quality of the sub-polygon
      /// i…j, K: its apex). New tets for the triangle (i, k, j), i < k < j
      /// in ring order: (r_i, r_k, r_j, b) and (r_i, r_j, r_k, a), both
      /// positive. Returns the worst quality of the whole.
      double
      triangulate_ring(const EdgeRing &r)
      {
        const unsigned int m  = r.size;
        auto               q3 = [&](unsigned int i, unsigned int k, unsigned int j) {
          const auto &v = r.vertex;
          return std::min(tet_quality(x[v[i]], x[v[k]], x[v[j]], x[r.b]), tet_quality(x[v[i]], x[v[j]], x[v[k]], x[r.a]));
        };
        for (unsigned int i = 0; i + 1 < m; ++i)
          Q[i][i + 1] = infinity;
        for (unsigned int len = 2; len < m; ++len)
          for (unsigned int i = 0; i + len < m; ++i)
            {
              const unsigned int j = i + len;
              Q[i][j]              = -infinity;
              for (unsigned int k = i + 1; k < j; ++k)
                {
                  const double q = std::min({Q[i][k], Q[k][j], q3(i, k, j)});
                  if (q > Q[i][j])
                    Q[i][j] = q, K[i][j] = k;
                }
            }
        return Q[0][m - 1];
      }

      /// The tets of the triangulation found by triangulate_ring.
      void
      collect_tets(const EdgeRing &r, std::vector<Tet> &tets)
      {
        tets.clear();
        stack.assign(1, {0u, r.size - 1});
        while (!stack.empty())
          {
            const auto [i, j] = stack.back();
            stack.pop_back();
            if (j < i + 2)
              continue;
            const unsigned int k = K[i][j];
            tets.push_back({{r.vertex[i], r.vertex[k], r.vertex[j], r.b}});
            tets.push_back({{r.vertex[i], r.vertex[j], r.vertex[k], r.a}});
            stack.emplace_back(i, k);
            stack.emplace_back(k, j);
          }
      }

      const std::vector<Point<3>>            &x;
      const std::vector<Tet>                 &cells;
      const std::vector<std::array<int, 4>>  &nbr;
      const std::vector<char>                &keep;
      const double                            sliver_factor;
      std::vector<char>                       changed;
      std::vector<Tet>                        added;
      EdgeRing                                ring;
      std::array<std::array<double, max_ring>, max_ring>       Q;
      std::array<std::array<unsigned int, max_ring>, max_ring> K;
      std::vector<Tet>                                   plan, best_plan;
      std::vector<std::pair<unsigned int, unsigned int>> stack;
      std::vector<int>                                   best_cells;
    };
  } // namespace

  unsigned int
  remove_slivers_by_edge_removal(const std::vector<Point<3>>             &x,
                                 std::vector<std::array<unsigned int, 4>> &cells,
                                 std::vector<std::array<int, 4>>          &nbr,
                                 std::vector<char>                        &keep,
                                 std::vector<int>                         &origin,
                                 double                                    sliver_factor)
  {
    SliverFlipper      flipper(x, cells, nbr, keep, sliver_factor);
    const unsigned int fixed = flipper.find_flips();
    if (fixed == 0)
      {
        origin.resize(cells.size());
        std::iota(origin.begin(), origin.end(), 0);
        return 0;
      }
    std::vector<Tet>  out;
    std::vector<char> out_keep;
    flipper.replace_cells(out, out_keep, origin);
    cells.swap(out);
    keep.swap(out_keep);
    nbr = face_neighbours<3>(cells);
    return fixed;
  }
} // namespace pfem_cut::remeshing
