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
  SelfContact<dim>::SelfContact(const ContactParameters &law, const RigidTool<dim> *tool, unsigned int excluded_hops)
    : law(law)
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
      {
        boundary_length.resize(x_n.size());
        for (const unsigned int w : boundary_vertices)
          boundary_length[w] = 0.5 * (previous_vertex(w, x_n).distance(x_n[w]) + next_vertex(w, x_n).distance(x_n[w]));
      }
    if constexpr (dim == 2)
      for (const unsigned int v : boundary_vertices)
        {
          const Point<2>       x  = x_n[v] + du[v];
          const Tensor<1, 2>   nv = outward_normal(previous_vertex(v, x_n), next_vertex(v, x_n));
          const double         A  = boundary_length[v];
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
              // The gap is measured from the contact distance c L(ξ) off the
              // segment (the class comment); g_n, the fold test's, from the
              // segment itself.
              const unsigned int sa = segments[s][0], sb = segments[s][1];
              const double       La = boundary_length[sa], Lb = boundary_length[sb];
              const double       c   = law.self_contact_distance;
              const Tensor<1, 2> n   = outward_normal(a, b);
              const double       l   = std::sqrt(l2);
              const double       raw = (x - a) * n;
              const double       g   = raw - c * ((1 - xi) * La + xi * Lb);
              const double       g_n = (x_n[v] - a) * n;
              // Contact is a vertex that meets the segment in this step, or
              // that the penalty holds at a small penetration: one already
              // deep behind it at x_n is a fold of the surface, not contact.
              if (!(g < 0) || raw < -0.25 * l || g_n < -0.05 * l || nv * n > -0.3 ||
                  near_along_boundary(v, s) || near_tool(a, t_n + dt, A) || near_tool(b, t_n + dt, A))
                continue;
              // The tool contact's smoothed law: with the plain ε_N g the
              // stiffness jumps by ε_N A at first touch, and a vertex whose
              // equilibrium lies at g ≈ 0 makes Newton cycle (doc/contact.md).
              double             slope;
              const double       g_eff = law.effective_penetration(-g, slope);
              const Tensor<1, 2> f     = slope * g_eff * A * n;
              system.add_force(v, f);
              system.add_force(sa, -(1 - xi) * f);
              system.add_force(sb, -xi * f);
              // −∂f/∂x at v, and at a and b through f and ξ(x), ∂ξ/∂x = t/l²;
              // ∂g/∂x = n − c (L_b − L_a) t/l² (the contact distance along
              // the segment).
              const Tensor<2, 2> K = slope * A * outer_product(n, n - c * (Lb - La) * t / l2),
                                 F = outer_product(f, t / l2);
              system.add_stiffness(v, v, K);
              system.add_stiffness(sa, v, -(1 - xi) * K - F);
              system.add_stiffness(sb, v, -xi * K + F);
              ++active;
              deepest = std::max(deepest, -g);
              break;
            }
        }
  }

  template <int dim>
  std::vector<std::array<unsigned int, 2>>
  self_contact_couplings(const SimplexMesh<dim> &mesh)
  {
    std::vector<std::array<unsigned int, 2>> pairs;
    if constexpr (dim == 2)
      {
        std::vector<unsigned int> boundary_vertices;
        for (const auto &face : mesh.boundary_faces)
          boundary_vertices.insert(boundary_vertices.end(), face.vertices.begin(), face.vertices.end());
        std::sort(boundary_vertices.begin(), boundary_vertices.end());
        boundary_vertices.erase(std::unique(boundary_vertices.begin(), boundary_vertices.end()),
                                boundary_vertices.end());
        // The step moves the surfaces by a few µm: a pair that meets within
        // the step lies well inside half a segment at x_n.
        for (const auto &face : mesh.boundary_faces)
          {
            const unsigned int  a = face.vertices[0], b = face.vertices[1];
            const Point<2>     &xa = mesh.vertices[a];
            const Tensor<1, 2>  t  = mesh.vertices[b] - xa;
            const double        l2 = t.norm_square();
            for (const unsigned int v : boundary_vertices)
              {
                if (v == a || v == b)
                  continue;
                const double   xi = std::clamp((mesh.vertices[v] - xa) * t / l2, 0.0, 1.0);
                const Point<2> p  = xa + xi * t;
                if (mesh.vertices[v].distance_square(p) < 0.25 * l2)
                  {
                    pairs.push_back({{std::min(a, v), std::max(a, v)}});
                    pairs.push_back({{std::min(b, v), std::max(b, v)}});
                  }
              }
          }
        std::sort(pairs.begin(), pairs.end());
        pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
      }
    return pairs;
  }

  template std::vector<std::array<unsigned int, 2>> self_contact_couplings(const SimplexMesh<2> &);
  template std::vector<std::array<unsigned int, 2>> self_contact_couplings(const SimplexMesh<3> &);

  template class SelfContact<2>;
  template class SelfContact<3>;
} // namespace pfem_cut
