// Self-contact of the workpiece in 2D (doc/contact.md, "Self-contact").
#include <pfem_cut/contact/self_contact.h>

#include <algorithm>
#include <cmath>

namespace pfem_cut
{
  namespace
  {
    constexpr unsigned int none = numbers::invalid_unsigned_int;

    /// Outward unit normal of the boundary segment a → b (body on the left).
    inline Tensor<1, 2>
    outward_normal(const Point<2> &a, const Point<2> &b)
    {
      Tensor<1, 2> n;
      n[0] = b[1] - a[1];
      n[1] = a[0] - b[0];
      return n / n.norm();
    }
  } // namespace

  template <int dim>
  SelfContact<dim>::SelfContact(double penalty, const RigidTool<dim> *tool, unsigned int excluded_hops)
    : penalty(penalty)
    , tool(tool)
    , excluded_hops(excluded_hops)
  {}

  template <int dim>
  void
  SelfContact<dim>::set_mesh(const Triangulation<dim> &tria)
  {
    segments.clear();
    boundary_vertices.clear();
    vertex_segments.assign(tria.n_vertices(), {{none, none}});
    if constexpr (dim == 2)
      for (const auto &cell : tria.active_cell_iterators())
        for (const unsigned int f : cell->face_indices())
          if (cell->face(f)->at_boundary())
            {
              unsigned int   a = cell->face(f)->vertex_index(0), b = cell->face(f)->vertex_index(1);
              const Point<2> c = cell->center();
              const Point<2> &xa = cell->face(f)->vertex(0), &xb = cell->face(f)->vertex(1);
              // Body on the left of a → b.
              if ((xb[0] - xa[0]) * (c[1] - xa[1]) - (xb[1] - xa[1]) * (c[0] - xa[0]) < 0)
                std::swap(a, b);
              vertex_segments[a][0] = segments.size();
              vertex_segments[b][1] = segments.size();
              segments.push_back({{a, b}});
            }
    for (unsigned int v = 0; v < vertex_segments.size(); ++v)
      if (vertex_segments[v][0] != none && vertex_segments[v][1] != none)
        boundary_vertices.push_back(v);
  }

  template <int dim>
  bool
  SelfContact<dim>::near_along_boundary(unsigned int v, unsigned int s) const
  {
    // Walk excluded_hops segments both ways along the boundary from v.
    for (unsigned int dir = 0; dir < 2; ++dir)
      {
        unsigned int w = v;
        for (unsigned int hop = 0; hop < excluded_hops && w != none; ++hop)
          {
            const unsigned int t = vertex_segments[w][dir];
            if (t == none)
              break;
            if (t == s)
              return true;
            w = segments[t][dir == 0 ? 1 : 0];
          }
      }
    return false;
  }

  template <int dim>
  bool
  SelfContact<dim>::near_tool(const Point<dim> &x, double t, double band) const
  {
    return tool && tool->signed_distance(x, t) < band;
  }

  template <int dim>
  void
  SelfContact<dim>::assemble(const std::vector<Point<dim>>     &x_n,
                             const std::vector<Tensor<1, dim>> &du,
                             const std::vector<double> & /*boundary_measure*/,
                             double t_n,
                             double dt,
                             NodalSystem<dim> &system) const
  {
    active  = 0;
    deepest = 0;
    if constexpr (dim == 2)
      for (const unsigned int v : boundary_vertices)
        {
          const auto          &vs = vertex_segments[v];
          const Point<2>       x  = x_n[v] + du[v];
          const Point<2>      &prev = x_n[segments[vs[1]][0]], &next = x_n[segments[vs[0]][1]];
          const Tensor<1, 2>   nv   = outward_normal(prev, next);
          const double         A    = 0.5 * (prev.distance(x_n[v]) + next.distance(x_n[v]));
          if (near_tool(x, t_n + dt, A))
            continue;
          for (unsigned int s = 0; s < segments.size(); ++s)
            {
              const Point<2>    &a = x_n[segments[s][0]], &b = x_n[segments[s][1]];
              const Tensor<1, 2> t = b - a;
              const double       l2 = t.norm_square();
              const double       xi = (x - a) * t / l2;
              if (xi < 0 || xi > 1)
                continue;
              const Tensor<1, 2> n   = outward_normal(a, b);
              const double       g   = (x - a) * n;
              const double       l   = std::sqrt(l2);
              const double       g_n = (x_n[v] - a) * n;
              // Contact is a vertex that meets the segment in this step, or
              // that the penalty holds at a small penetration: one already
              // deep behind it at x_n is a fold of the surface, not contact.
              if (!(g < 0) || -g > 0.25 * l || g_n < -0.05 * l || nv * n > -0.3 || near_along_boundary(v, s) ||
                  near_tool(a, t_n + dt, A) || near_tool(b, t_n + dt, A))
                continue;
              const Tensor<1, 2> f = penalty * A * (-g) * n;
              system.add_force(v, f);
              system.add_force(segments[s][0], -(1 - xi) * f);
              system.add_force(segments[s][1], -xi * f);
              system.add_stiffness(v, v, penalty * A * outer_product(n, n));
              ++active;
              deepest = std::max(deepest, -g);
              break;
            }
        }
  }

  template class SelfContact<2>;
  template class SelfContact<3>;
} // namespace pfem_cut
