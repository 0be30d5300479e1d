// Refinement and coarsening by equidistribution of the plastic power
// (Section 3.2).
#include <pfem_cut/pfem/node_removal.h>
#include <pfem_cut/pfem/refinement.h>

#include <algorithm>

namespace pfem_cut::remeshing
{
  namespace
  {
    using Edge = std::pair<unsigned int, unsigned int>;

    inline Edge
    edge_key(unsigned int a, unsigned int b)
    {
      return Edge(std::min(a, b), std::max(a, b));
    }

    /// P_K = ∫_K σ_y ξ̇ dV of every simplex, with the P1 nodal density.
    template <int dim>
    std::vector<double>
    cell_plastic_power(const RemeshState<dim> &s, unsigned int field)
    {
      std::vector<double> power(s.cells.size());
      for (unsigned int c = 0; c < s.cells.size(); ++c)
        {
          double sum = 0;
          for (const unsigned int v : s.cells[c])
            sum += s.cloud.field(v, field);
          power[c] = s.measure[c] * sum / (dim + 1);
        }
      return power;
    }

    /// The edges of the α-shape's boundary faces (sorted keys).
    template <int dim>
    std::vector<Edge>
    boundary_edges_of(const RemeshState<dim> &s)
    {
      std::vector<Edge> edges_out;
      for (unsigned int c = 0; c < s.cells.size(); ++c)
        if (s.keep[c])
          for (unsigned int i = 0; i <= dim; ++i)
            if (s.is_boundary_face(c, i))
              for (const auto &e : edges<dim>())
                if (e[0] != i && e[1] != i)
                  edges_out.push_back(edge_key(s.cells[c][e[0]], s.cells[c][e[1]]));
      std::sort(edges_out.begin(), edges_out.end());
      edges_out.erase(std::unique(edges_out.begin(), edges_out.end()), edges_out.end());
      return edges_out;
    }

    template <int dim>
    Edge
    longest_edge(const typename RemeshState<dim>::Cell &cell, const Simplex<dim> &x)
    {
      unsigned int best = 0;
      double       lmax = -1;
      for (unsigned int k = 0; k < edges<dim>().size(); ++k)
        {
          const double l = x[edges<dim>()[k][0]].distance(x[edges<dim>()[k][1]]);
          if (l > lmax)
            lmax = l, best = k;
        }
      return edge_key(cell[edges<dim>()[best][0]], cell[edges<dim>()[best][1]]);
    }

    /// Barycentric weights of the new particle of simplex c, and its tags.
    /// A simplex on the boundary gets its particle at the centroid of its
    /// largest boundary face: on the surface, with the tags all face
    /// vertices share. An interior particle right under a coarse surface
    /// would leave flat caps between them that the α-shape removes;
    /// refining the surface with the volume avoids that.
    template <int dim>
    std::array<double, dim + 1>
    insertion_weights(const RemeshState<dim> &s,
                      unsigned int            c,
                      const Simplex<dim>     &x,
                      std::uint64_t          &tags,
                      bool                   &on_surface)
    {
      std::array<double, dim + 1> w;
      w.fill(1.0 / (dim + 1));
      tags              = 0;
      int    face       = -1;
      double face_scale = -1;
      for (unsigned int i = 0; i <= dim; ++i)
        if (s.is_boundary_face(c, i))
          if (const double fm = scaled_face_measure<dim>(x, i); fm > face_scale)
            face_scale = fm, face = i;
      on_surface = face >= 0;
      if (on_surface)
        {
          tags = ~std::uint64_t(0);
          for (unsigned int v = 0; v <= dim; ++v)
            {
              w[v] = (int(v) == face) ? 0.0 : 1.0 / dim;
              if (int(v) != face)
                tags &= s.cloud.boundary_tags[s.cells[c][v]];
            }
        }
      else if (s.parameters.insertion_rule == RemeshParameters::InsertionRule::circumcenter)
        {
          // Falls back to the centroid if the circumcentre lies outside.
          const auto l = barycentric<dim>(x, x[0] + circumcenter_offset<dim>(x));
          if (*std::min_element(l.begin(), l.end()) >= 0)
            w = l;
        }
      return w;
    }

    /// The particles of Section 3.2's insertion: one per element with
    /// P_K > TOL; the longest-edge rule splits each such edge once, on the
    /// surface for a boundary edge (the new particle inherits the tags both
    /// ends share, so the boundary ids stay put).
    template <int dim>
    NewParticles<dim>
    refinement_particles(const RemeshState<dim> &s, const std::vector<double> &power)
    {
      const auto        &P  = s.parameters;
      const unsigned int nf = s.cloud.n_fields();
      const bool         split_longest_edge = P.insertion_rule == RemeshParameters::InsertionRule::longest_edge;
      NewParticles<dim>  add;
      std::vector<Edge>  split_edges;
      for (unsigned int c = 0; c < s.cells.size(); ++c)
        {
          if (!s.keep[c] || !(power[c] > P.refinement_tolerance) ||
              !(s.mean_edge[c] > s.min_element_size_at(s.centroid(s.cells[c]))))
            continue;
          const Simplex<dim> x = s.simplex(s.cells[c]);
          if (split_longest_edge)
            {
              split_edges.push_back(longest_edge<dim>(s.cells[c], x));
              continue;
            }
          std::uint64_t tags;
          bool          on_surface;
          const auto    w = insertion_weights(s, c, x, tags, on_surface);
          Point<dim>    p;
          for (unsigned int v = 0; v <= dim; ++v)
            p += w[v] * x[v];
          // On a convex tool edge the chord lies inside the tool by the
          // sagitta l²/8R (3 µm for l = 0.1 mm, R = 0.4 mm: ten times the
          // penetration the penalty holds); on the surface, the new particle
          // brings the contact force of its neighbours, not a jump.
          if (on_surface)
            p = s.onto_obstacle_surface(p, s.mean_edge[c]);
          const std::size_t first = add.values.size();
          add.values.resize(first + nf, 0.0);
          for (unsigned int v = 0; v <= dim; ++v)
            for (unsigned int f = 0; f < nf; ++f)
              add.values[first + f] += w[v] * s.cloud.field(s.cells[c][v], f);
          add.points.push_back(p);
          add.tags.push_back(tags);
        }
      if (split_edges.empty())
        return add;
      const std::vector<Edge> boundary_edges = boundary_edges_of(s);
      std::sort(split_edges.begin(), split_edges.end());
      split_edges.erase(std::unique(split_edges.begin(), split_edges.end()), split_edges.end());
      for (const auto &[a, b] : split_edges)
        {
          const Point<dim> &xa = s.cloud.positions[a], &xb = s.cloud.positions[b];
          const bool on_surface = std::binary_search(boundary_edges.begin(), boundary_edges.end(), Edge(a, b));
          const Point<dim> mid(0.5 * (xa + xb));
          add.points.push_back(on_surface ? s.onto_obstacle_surface(mid, xa.distance(xb)) : mid);
          add.tags.push_back(on_surface ? (s.cloud.boundary_tags[a] & s.cloud.boundary_tags[b]) : 0);
          for (unsigned int f = 0; f < nf; ++f)
            add.values.push_back(0.5 * (s.cloud.field(a, f) + s.cloud.field(b, f)));
        }
      return add;
    }

    /// The kept simplices around each particle (compressed rows: those of
    /// particle v are patch[start[v]] … patch[start[v+1]−1]).
    template <int dim>
    void
    cell_patches(const RemeshState<dim> &s, std::vector<unsigned int> &start, std::vector<unsigned int> &patch)
    {
      const unsigned int n = s.cloud.size();
      start.assign(n + 1, 0);
      for (unsigned int c = 0; c < s.cells.size(); ++c)
        if (s.keep[c])
          for (const unsigned int v : s.cells[c])
            ++start[v + 1];
      for (unsigned int v = 0; v < n; ++v)
        start[v + 1] += start[v];
      patch.resize(start[n]);
      std::vector<unsigned int> fill(start.begin(), start.end() - 1);
      for (unsigned int c = 0; c < s.cells.size(); ++c)
        if (s.keep[c])
          for (const unsigned int v : s.cells[c])
            patch[fill[v]++] = c;
    }

    /// Coarsening: an interior, untagged particle all of whose simplices
    /// carry P_K < factor·TOL and are small enough that merging them (size
    /// ~ doubles) stays below the maximum size. Independent set: no two
    /// neighbours go in the same pass; none next to an element being refined.
    template <int dim>
    std::vector<unsigned int>
    coarsening_particles(const RemeshState<dim> &s, const std::vector<double> &power)
    {
      const auto               &P = s.parameters;
      std::vector<unsigned int> coarsen;
      if (!(P.coarsening_factor > 0))
        return coarsen;
      std::vector<unsigned int> start, patch;
      cell_patches(s, start, patch);
      std::vector<char> locked(s.cloud.size(), 0);
      for (unsigned int c = 0; c < s.cells.size(); ++c)
        if (s.keep[c] && power[c] > P.refinement_tolerance)
          for (const unsigned int v : s.cells[c])
            locked[v] = 1;
      for (unsigned int v = 0; v < s.cloud.size(); ++v)
        {
          if (!s.alive[v] || locked[v] || s.on_boundary[v] || s.cloud.boundary_tags[v] != 0 ||
              start[v] == start[v + 1])
            continue;
          bool ok = true;
          for (unsigned int k = start[v]; k < start[v + 1] && ok; ++k)
            ok = power[patch[k]] < P.coarsening_factor * P.refinement_tolerance &&
                 2.0 * s.mean_edge[patch[k]] <= P.max_element_size;
          if (!ok)
            continue;
          coarsen.push_back(v);
          for (unsigned int k = start[v]; k < start[v + 1]; ++k)
            for (const unsigned int u : s.cells[patch[k]])
              locked[u] = 1;
        }
      return coarsen;
    }
  } // namespace

  template <int dim>
  void
  refine_and_coarsen(RemeshState<dim> &s, unsigned int plastic_power_field)
  {
    const std::vector<double>       power   = cell_plastic_power(s, plastic_power_field);
    const NewParticles<dim>         add     = refinement_particles(s, power);
    const std::vector<unsigned int> coarsen = coarsening_particles(s, power);
    if (add.points.empty() && coarsen.empty())
      return;
    for (const unsigned int v : coarsen)
      s.alive[v] = 0;
    s.report.removed_coarsening += coarsen.size();
    s.insert(add);
    run_quality_control(s);
  }

  template void refine_and_coarsen(RemeshState<2> &, unsigned int);
  template void refine_and_coarsen(RemeshState<3> &, unsigned int);
} // namespace pfem_cut::remeshing
