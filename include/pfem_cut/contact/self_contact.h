#pragma once

#include <deal.II/grid/tria.h>

#include <pfem_cut/contact/penalty_contact.h>
#include <pfem_cut/contact/rigid_tool.h>
#include <pfem_cut/geometry/simplex_mesh.h>
#include <pfem_cut/mechanics/mixed_mechanics.h>

#include <array>
#include <vector>

namespace pfem_cut
{
  /**
   * Penalty contact of the workpiece with itself (2D): a curled chip that
   * closes on the machined or the free surface. The α-shape keeps the gap
   * between the two surfaces open (Remeshing/Keep gaps open), and this keeps
   * them from passing through each other.
   *
   * Node to segment: a boundary vertex v at x = x_n + Δu that lies behind a
   * boundary segment (a, b) of x_n, g = (x − x_a)·n < 0 with n the segment's
   * outward normal and the projection inside the segment, gets
   *   f_v = ε_N A (−g) n,   A = the vertex's boundary length,
   * and the segment the reaction −f_v, shared by the projection's weights
   * (1 − ξ, ξ). The segment is taken at x_n within the step (the step's
   * motion, 4 µm in cut2d, is small against h), so the forces depend on x
   * alone: the tangent has v's own block ε_N A n⊗n and the blocks of the
   * reactions, −∂f_a/∂x and −∂f_b/∂x (rows a and b, column v). Those land
   * in the matrix where the layout has entries for the pair
   * (self_contact_couplings()); a pair that meets without them keeps only
   * v's block, and Newton then converges linearly.
   * The gap g is measured from the contact distance c L(ξ) off the segment
   * (Contact/Self contact distance c; L(ξ) = (1 − ξ) L_a + ξ L_b, L_a and L_b
   * the boundary lengths of the segment's ends), so that the surfaces are
   * held about c h apart: a vertex of one surface much closer to the other
   * lies in the circumcircles of that surface's cells, and the Delaunay
   * triangulation joins it to them (doc/contact.md). L(ξ) is continuous
   * where two segments meet, so the force does not jump there when their
   * lengths differ; ∂g/∂x = n − c (L_b − L_a) t/l² enters the tangent.
   * Pairs that are close along the boundary itself (within
   * `excluded_hops` boundary edges), that face the same way (n_v·n > −0.3)
   * that lie deeper than a quarter of the segment's length behind it, or whose vertex
   * already lay behind the segment by more than 5% of its length at x_n
   * (the penalty holds contact at ~0.4% of h) are not contact: a corner
   * or a fold of the surface, not two surfaces that met. With a tool, the
   * vertices within one boundary edge of the tool are left to the tool's
   * contact: along the tool face the α-shape boundary is jagged, and its
   * notches are no surfaces that met.
   *
   * In 3D assemble() adds nothing (doc/contact.md).
   */
  template <int dim>
  class SelfContact : public NodalContribution<dim>
  {
  public:
    /// `law`: ε_N and the smoothing δ of the tool contact (the pressure and
    /// its slope continuous at first touch); `tool` (may be null) at
    /// t_n + Δt: see the class comment.
    SelfContact(const ContactParameters &law, const RigidTool<dim> *tool, unsigned int excluded_hops = 6);

    /// The boundary segments of a new mesh, oriented with the body on
    /// their left (outward normal to the right of b − a).
    void set_mesh(const Triangulation<dim> &tria);

    void assemble(const std::vector<Point<dim>>     &x_n,
                  const std::vector<Tensor<1, dim>> &du,
                  const std::vector<double>         &boundary_measure,
                  double                             t_n,
                  double                             dt,
                  NodalSystem<dim>                  &system) const override;

    /// Vertices in contact at the last call, and the largest penetration.
    unsigned int n_active() const { return active; }
    double       max_penetration() const { return deepest; }

  private:
    /// Whether segment s touches vertex v or one of its boundary neighbours
    /// within excluded_hops.
    bool near_along_boundary(unsigned int v, unsigned int s) const;

    /// Whether x lies within `band` of the tool at time t.
    bool near_tool(const Point<dim> &x, double t, double band) const;

    /// The boundary vertex before and after boundary vertex v, at x.
    const Point<dim> &previous_vertex(unsigned int v, const std::vector<Point<dim>> &x) const
    {
      return x[segments[vertex_segments[v][1]][0]];
    }
    const Point<dim> &next_vertex(unsigned int v, const std::vector<Point<dim>> &x) const
    {
      return x[segments[vertex_segments[v][0]][1]];
    }

    ContactParameters                       law;
    const RigidTool<dim>                   *tool;
    unsigned int                            excluded_hops;
    std::vector<std::array<unsigned int, 2>> segments;
    /// Per vertex: the segment it starts and the one it ends (or invalid).
    std::vector<std::array<unsigned int, 2>> vertex_segments;
    std::vector<unsigned int>               boundary_vertices;
    /// Per vertex: its boundary length at x_n (the mean of its two
    /// segments), set by assemble(); the contact distance interpolates it.
    mutable std::vector<double>             boundary_length;
    mutable unsigned int                    active  = 0;
    mutable double                          deepest = 0;
  };

  /// The vertex pairs a self-contact step may couple on `mesh` (2D): each
  /// boundary vertex with the ends of every boundary segment it does not
  /// share that lies within half the segment's length of it, sorted. For
  /// MixedMechanics::set_vertex_couplings; empty in 3D.
  template <int dim>
  std::vector<std::array<unsigned int, 2>>
  self_contact_couplings(const SimplexMesh<dim> &mesh);

  /// Several nodal contributions (the tool's contact and self-contact) as one.
  template <int dim>
  class NodalContributionSum : public NodalContribution<dim>
  {
  public:
    void add(const NodalContribution<dim> *c)
    {
      if (c)
        parts.push_back(c);
    }
    void assemble(const std::vector<Point<dim>>     &x_n,
                  const std::vector<Tensor<1, dim>> &du,
                  const std::vector<double>         &boundary_measure,
                  double                             t_n,
                  double                             dt,
                  NodalSystem<dim>                  &system) const override
    {
      for (const auto *c : parts)
        c->assemble(x_n, du, boundary_measure, t_n, dt, system);
    }

  private:
    std::vector<const NodalContribution<dim> *> parts;
  };
} // namespace pfem_cut
