// The material-preserving rule of the α-shape (doc/pfem.md, "Material that
// grew").
#include <pfem_cut/pfem/material_preservation.h>
#include <pfem_cut/pfem/node_removal.h>

#include <algorithm>
#include <cmath>
#include <utility>

namespace pfem_cut::remeshing
{
  namespace
  {
    /// A particle at the centroid of every simplex that the α test removed
    /// (not as a sliver, nor for the obstacle) inside the previous mesh.
    /// Slivers carry no volume (e.g. three nearly collinear particles of a
    /// flat surface, whose centroid lies on the old boundary): they go.
    template <int dim>
    NewParticles<dim>
    grown_material_particles(const RemeshState<dim> &s)
    {
      const unsigned int  nf = s.cloud.n_fields();
      std::vector<double> values(nf);
      NewParticles<dim>   add;
      for (unsigned int c = 0; c < s.cells.size(); ++c)
        {
          if (s.keep[c] || s.in_obstacle[c] || s.passes_radius_test(c) || s.is_sliver(c))
            continue;
          const Point<dim> p = s.centroid(s.cells[c]);
          if (!s.previous->contains(p))
            continue;
          std::fill(values.begin(), values.end(), 0.0);
          for (const unsigned int v : s.cells[c])
            for (unsigned int f = 0; f < nf; ++f)
              values[f] += s.cloud.field(v, f) / double(dim + 1);
          add.points.push_back(p);
          add.tags.push_back(0);
          add.values.insert(add.values.end(), values.begin(), values.end());
        }
      return add;
    }

    /// Whether the tool's surface normals at the ends of the chord a–b turn
    /// by more than Maximum chord turn: the chord spans the tool's edge
    /// (a sharp edge, or an arc coarse against the spacing), where the
    /// material separates into chip and machined surface. Particles on the
    /// tool surface along it would wrap the material round the edge
    /// (measured on prm/cut2d_rake6.prm, edge radius 0.02 mm at 0.05 mm
    /// particles: 58 Δt cut-backs against 8).
    template <int dim>
    bool
    spans_tool_edge(const RemeshState<dim> &s, const Point<dim> &xa, const Point<dim> &xb)
    {
      const double         l  = xa.distance(xb);
      const Tensor<1, dim> na = s.obstacle_gradient(xa, l), nb = s.obstacle_gradient(xb, l);
      const double         norms = na.norm() * nb.norm();
      return !(norms > 0) || na * nb < std::cos(s.parameters.max_chord_turn) * norms;
    }

    /// How many pieces the chord a–b of an obstacle cell is cut into: its
    /// sagitta (the depth of its midpoint) shrinks as 1/k² on k pieces, and
    /// each piece keeps half the obstacle test's limit at most. Zero if the
    /// chord stays: it does not reach deeper than the limit, one of its
    /// ends has penetrated that deep (the contact's business, and no
    /// surface to project onto between them), or it spans the tool's edge.
    template <int dim>
    unsigned int
    chord_pieces(const RemeshState<dim> &s, const Point<dim> &xa, const Point<dim> &xb, double limit)
    {
      if (s.obstacle(xa) < -limit || s.obstacle(xb) < -limit)
        return 0;
      const double depth = -s.obstacle(Point<dim>(0.5 * (xa + xb)));
      if (!(depth > limit) || spans_tool_edge(s, xa, xb))
        return 0;
      return std::min(8u, static_cast<unsigned int>(std::ceil(std::sqrt(2 * depth / limit))));
    }

    /// Particles on the tool surface along the chords through which the
    /// tool has ploughed into a previous cell (doc/pfem.md, "Material at
    /// the tool"). Such a cell is material: the node-to-surface penalty
    /// holds its particles out of the tool but not its edges, so the tool
    /// goes into it as the particles spread round the edge arc, until the
    /// obstacle test removes it with all its area (2.2% of the area of
    /// cut2d at 0.075 mm over its 500 steps). Cut at k − 1 points projected
    /// onto the tool surface, it keeps the part outside the tool; the pieces
    /// inside the tool fail the obstacle test again and go (they are not
    /// previous cells). An edge shared by several such cells is cut once,
    /// with the smallest of their limits.
    template <int dim>
    NewParticles<dim>
    obstacle_chord_particles(const RemeshState<dim> &s)
    {
      NewParticles<dim> add;
      if (!s.obstacle || !s.previous)
        return add;
      const unsigned int n_old = s.input.size();
      std::vector<std::pair<std::pair<unsigned int, unsigned int>, double>> chords;
      for (unsigned int c = 0; c < s.cells.size(); ++c)
        {
          const auto &cell = s.cells[c];
          if (!s.in_obstacle[c] || *std::max_element(cell.begin(), cell.end()) >= n_old ||
              !s.previous->has_cell(cell))
            continue;
          for (const auto &e : edges<dim>())
            chords.emplace_back(std::minmax(cell[e[0]], cell[e[1]]),
                                s.parameters.obstacle_depth_factor * s.cell_h[c]);
        }
      std::sort(chords.begin(), chords.end());
      const unsigned int nf = s.cloud.n_fields();
      for (std::size_t k = 0; k < chords.size(); ++k)
        {
          if (k > 0 && chords[k].first == chords[k - 1].first)
            continue;
          const auto [a, b]    = chords[k].first;
          const Point<dim>  &xa = s.cloud.positions[a], &xb = s.cloud.positions[b];
          const unsigned int n = chord_pieces(s, xa, xb, chords[k].second);
          const double       l = xa.distance(xb);
          for (unsigned int i = 1; i < n; ++i)
            {
              const double t = double(i) / n;
              add.points.push_back(s.onto_obstacle_surface(Point<dim>((1 - t) * xa + t * xb), l));
              add.tags.push_back(s.cloud.boundary_tags[a] & s.cloud.boundary_tags[b]);
              for (unsigned int f = 0; f < nf; ++f)
                add.values.push_back((1 - t) * s.cloud.field(a, f) + t * s.cloud.field(b, f));
            }
        }
      return add;
    }
  } // namespace

  template <int dim>
  void
  keep_material_at_obstacle(RemeshState<dim> &s)
  {
    const NewParticles<dim> add = obstacle_chord_particles(s);
    if (add.points.empty())
      return;
    s.report.inserted_preserving += s.insert(add);
    run_quality_control(s);
  }

  template <int dim>
  void
  preserve_grown_material(RemeshState<dim> &s)
  {
    if (!s.previous)
      return;
    for (unsigned int round = 0; round < 3; ++round)
      {
        const NewParticles<dim> add = grown_material_particles(s);
        if (add.points.empty())
          return;
        s.report.inserted_preserving += s.insert(add);
        run_quality_control(s);
      }
  }

  template void keep_material_at_obstacle(RemeshState<2> &);
  template void keep_material_at_obstacle(RemeshState<3> &);
  template void preserve_grown_material(RemeshState<2> &);
  template void preserve_grown_material(RemeshState<3> &);
} // namespace pfem_cut::remeshing
