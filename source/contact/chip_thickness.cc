#include <pfem_cut/contact/chip_thickness.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <vector>

namespace pfem_cut
{
  namespace
  {
    using Chain = std::vector<Point<2>>;

    /// The closed boundary polygons of a 2D mesh, each as its vertices in
    /// order. A vertex where two parts of the boundary touch (four boundary
    /// edges) is passed through once; the loop then closes early, which only
    /// shortens the chip boundary seen below.
    std::vector<Chain>
    boundary_loops(const Triangulation<2> &tria)
    {
      std::map<unsigned int, std::vector<unsigned int>> next;
      std::map<unsigned int, Point<2>>                  where;
      for (const auto &cell : tria.active_cell_iterators())
        for (const unsigned int f : cell->face_indices())
          if (cell->face(f)->at_boundary())
            {
              const unsigned int a = cell->face(f)->vertex_index(0), b = cell->face(f)->vertex_index(1);
              next[a].push_back(b);
              next[b].push_back(a);
              where[a] = cell->face(f)->vertex(0);
              where[b] = cell->face(f)->vertex(1);
            }
      std::vector<Chain> loops;
      std::map<unsigned int, bool> seen;
      for (const auto &[start, unused] : next)
        {
          (void)unused;
          if (seen[start])
            continue;
          Chain        loop{where[start]};
          unsigned int current = start;
          seen[start]          = true;
          for (bool advanced = true; advanced;)
            {
              advanced = false;
              for (const unsigned int v : next[current])
                if (!seen[v])
                  {
                    seen[v] = advanced = true;
                    current            = v;
                    loop.push_back(where[v]);
                    break;
                  }
            }
          loops.push_back(std::move(loop));
        }
      return loops;
    }

    /// The longest stretch of consecutive loop vertices above `height`: the
    /// chip's boundary from its root on the rake side, around its free end,
    /// back to its root on the back side (a loop entirely above: the whole loop).
    Chain
    chip_boundary(const std::vector<Chain> &loops, double height)
    {
      Chain best;
      for (const Chain &loop : loops)
        {
          const std::size_t n = loop.size();
          std::size_t       below = n;
          for (std::size_t k = 0; k < n && below == n; ++k)
            if (!(loop[k][1] > height))
              below = k;
          if (below == n)
            {
              if (loop.size() > best.size())
                best = loop;
              continue;
            }
          Chain run;
          for (std::size_t s = 1; s <= n; ++s)
            {
              const Point<2> &p = loop[(below + s) % n];
              if (p[1] > height)
                run.push_back(p);
              if (!(p[1] > height) || s == n)
                {
                  if (run.size() > best.size())
                    best = run;
                  run.clear();
                }
            }
        }
      return best;
    }

    /// Splits the chip boundary at the chip's free end into its two sides,
    /// each ordered from the root to the free end. A zipper walks from the
    /// two roots along the chip, each time advancing the side whose next
    /// vertex gives the shorter link across the chip (the way a strip
    /// between two polylines is triangulated); the sides meet at the free end.
    std::pair<Chain, Chain>
    split_at_free_end(const Chain &boundary)
    {
      std::size_t i = 0, j = boundary.size() - 1;
      while (j - i > 1)
        if (boundary[i + 1].distance(boundary[j]) <= boundary[i].distance(boundary[j - 1]))
          ++i;
        else
          --j;
      Chain side_a(boundary.begin(), boundary.begin() + i + 1);
      Chain side_b(boundary.rbegin(), boundary.rbegin() + (boundary.size() - j));
      return {side_a, side_b};
    }

    /// Distance from p to the polyline `side`; `at_end` tells whether the
    /// nearest point is one of its two end vertices (p lies beyond the side's
    /// root or free end, not across from it).
    double
    distance_to_side(const Point<2> &p, const Chain &side, bool &at_end)
    {
      double best = std::numeric_limits<double>::infinity();
      at_end      = true;
      for (std::size_t m = 0; m + 1 < side.size(); ++m)
        {
          const Tensor<1, 2> e  = side[m + 1] - side[m];
          const double       e2 = e * e;
          const double       s  = e2 > 0 ? std::clamp(((p - side[m]) * e) / e2, 0.0, 1.0) : 0.0;
          const double       d  = p.distance(side[m] + s * e);
          if (d < best)
            {
              best   = d;
              at_end = (m == 0 && s == 0.0) || (m + 2 == side.size() && s == 1.0);
            }
        }
      return best;
    }
  } // namespace

  template <int dim>
  double
  chip_thickness(const Triangulation<dim> &tria, const RigidTool<dim> &tool, double t, double surface_y)
  {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    if constexpr (dim != 2)
      return nan;
    else
      {
        const double depth = surface_y - tool.position(t)[1];
        if (!(depth > 0))
          return nan;
        // Above half an uncut thickness over the free surface lies chip only:
        // the uncut surface and the shear zone's root stay out.
        const Chain boundary = chip_boundary(boundary_loops(tria), surface_y + 0.5 * depth);
        if (boundary.size() < 4)
          return nan;
        const auto [side_a, side_b] = split_at_free_end(boundary);
        // Local thickness at the vertices of the root half of either side (by
        // length along it: the chip formed last; the older half holds the
        // chip of the tool's entry, which thins to nothing at the free end):
        // the distance to the other side, where that side lies across.
        std::vector<double> local;
        for (const auto &[stations, other] : {std::pair(&side_a, &side_b), std::pair(&side_b, &side_a)})
          {
            double length = 0;
            for (std::size_t k = 1; k < stations->size(); ++k)
              length += (*stations)[k].distance((*stations)[k - 1]);
            double along = 0;
            for (std::size_t k = 0; k < stations->size() && along <= 0.5 * length; ++k)
              {
                bool         at_end;
                const double d = distance_to_side((*stations)[k], *other, at_end);
                if (!at_end)
                  local.push_back(d);
                if (k + 1 < stations->size())
                  along += (*stations)[k + 1].distance((*stations)[k]);
              }
          }
        if (local.size() < 3)
          return nan;
        // The median: robust to the stations at the root, where the back side
        // turns into the shear zone, and to a rough boundary.
        std::nth_element(local.begin(), local.begin() + local.size() / 2, local.end());
        const double upper = local[local.size() / 2];
        if (local.size() % 2 == 1)
          return upper;
        return 0.5 * (upper + *std::max_element(local.begin(), local.begin() + local.size() / 2));
      }
  }

  template double chip_thickness(const Triangulation<2> &, const RigidTool<2> &, double, double);
  template double chip_thickness(const Triangulation<3> &, const RigidTool<3> &, double, double);
} // namespace pfem_cut
