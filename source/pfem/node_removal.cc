// Quality control by node removal (Section 3.1).
#include <algorithm>
#include <cstdint>

#include <pfem_cut/pfem/alpha_shape.h>
#include <pfem_cut/pfem/node_removal.h>

namespace pfem_cut::remeshing
{
  namespace
  {
    /// Which node of a short edge or a sliver goes.
    template <int dim>
    class VictimChoice
    {
    public:
      explicit VictimChoice(const RemeshState<dim> &s)
        : s(s)
      {}

      /// How much a particle is worth keeping: interior untagged < boundary
      /// untagged < tagged (initial boundary, carries Dirichlet ids) < corners.
      int
      protection(unsigned int p) const
      {
        return 2 * __builtin_popcountll(s.cloud.boundary_tags[p]) + (s.on_boundary[p] ? 1 : 0);
      }

      /// Of several candidates the least protected goes; ties: the newest
      /// (largest index), so that inserted particles go before original
      /// ones. invalid_unsigned_int if it is a corner (two or more tags),
      /// which is never removed.
      unsigned int
      pick(const unsigned int *v, unsigned int n) const
      {
        unsigned int best = v[0];
        for (unsigned int k = 1; k < n; ++k)
          if (protection(v[k]) < protection(best) || (protection(v[k]) == protection(best) && v[k] > best))
            best = v[k];
        return may_go(best) ? best : numbers::invalid_unsigned_int;
      }

      /// Whether particle p may be removed at all (it is no corner).
      bool
      may_go(unsigned int p) const
      {
        return protection(p) < corner_protection;
      }

    private:
      static constexpr int    corner_protection = 4;
      const RemeshState<dim> &s;
    };

    /// One node of every kept edge shorter than the critical length factor
    /// times the mean h_p of its ends, or, with refinement, times the
    /// minimum element size at its midpoint if that is larger. h_p is the smallest mean edge
    /// of a particle's cells, so a cluster of close particles sets its own
    /// h_p and passes the test: at the tool edge, where the chip's particles
    /// crowd, cut2d at 0.075 mm with refinement (0.0375–0.15 mm, seed 1)
    /// had an edge of 2.7 µm among cells of 10 µm and stalled there at the
    /// minimum Δt; the size field's floor removes such clusters.
    template <int dim>
    void
    choose_short_edge_nodes(RemeshState<dim> &s, std::vector<char> &removed, std::vector<unsigned int> &victims)
    {
      const VictimChoice<dim> choice(s);
      for (unsigned int c = 0; c < s.cells.size(); ++c)
        if (s.keep[c])
          for (const auto &e : edges<dim>())
            {
              const unsigned int a = s.cells[c][e[0]], b = s.cells[c][e[1]];
              if (removed[a] || removed[b])
                continue;
              const Point<dim> &xa = s.cloud.positions[a], &xb = s.cloud.positions[b];
              const double      h_floor =
                s.parameters.adaptive_refinement ? s.min_element_size_at(Point<dim>(0.5 * (xa + xb))) : 0.0;
              if (!(xa.distance(xb) < s.parameters.critical_length_factor *
                                        std::max(0.5 * (s.node_h[a] + s.node_h[b]), h_floor)))
                continue;
              const unsigned int pair[2] = {a, b};
              const unsigned int v       = choice.pick(pair, 2);
              if (v == numbers::invalid_unsigned_int)
                continue;
              removed[v] = 1;
              victims.push_back(v);
              ++s.report.removed_short_edge;
            }
    }

    /// Whether a node of `cell` is already chosen to go in this pass.
    template <typename Cell>
    bool
    loses_a_node(const Cell &cell, const std::vector<char> &removed)
    {
      return std::any_of(cell.begin(), cell.end(), [&](unsigned int v) { return removed[v] != 0; });
    }

    /// One node of every kept (interior) sliver none of whose nodes goes yet.
    template <int dim>
    void
    choose_sliver_nodes(RemeshState<dim> &s, std::vector<char> &removed, std::vector<unsigned int> &victims)
    {
      const VictimChoice<dim> choice(s);
      for (unsigned int c = 0; c < s.cells.size(); ++c)
        if (s.keep[c] && s.is_sliver(c) && !loses_a_node(s.cells[c], removed))
          {
            const unsigned int v = choice.pick(s.cells[c].data(), dim + 1);
            if (v == numbers::invalid_unsigned_int)
              continue;
            removed[v] = 1;
            victims.push_back(v);
            ++s.report.removed_sliver;
          }
    }

    /// Whether sliver c of a 3D state is flat because its vertex i lies
    /// close to the face opposite it, not because that face is degenerate:
    /// the face has at least a quarter of the area of the equilateral
    /// triangle of the cell's mean edge. A sliver whose three tagged
    /// vertices lie nearly on a line along the boundary is flat whatever the
    /// fourth one does, and the fourth is then no particle off the plane.
    template <int dim>
    bool
    is_flat_because_of(const RemeshState<dim> &s, unsigned int c, unsigned int i)
    {
      static_assert(dim == 3, "3D only");
      const double area = 0.5 * scaled_face_measure<3>(s.simplex(s.cells[c]), i);
      return area >= 0.25 * regular_measure<2>(s.mean_edge[c]);
    }

    /// 3D: one node of every sliver, kept or carved, that lies flat on an
    /// initial boundary and none of whose nodes goes yet: three of its
    /// vertices share a tag, the fourth lacks it, and the sliver is flat
    /// because of the fourth (is_flat_because_of). That vertex is a particle
    /// (interior, or of another side) that has come within a sliver's
    /// thickness of the boundary: in the 3D slice of prm/cut3d.prm a particle
    /// inserted 28 µm from the side plane drifts onto it over 130 steps.
    /// Carving the sliver would make it a boundary particle of that plane
    /// without the plane's tag, so without its condition (u_z = 0): such
    /// particles left the slice by up to 0.24 mm, and the chip's side with
    /// them. It goes instead, and the plane stays made of tagged particles.
    /// Only one node per sliver and none of a sliver that already loses one:
    /// on the refined cut3d (seed 1) a particle 0.6 µm off the plane made
    /// slivers lying wholly in the plane, and taking, after it, the plane
    /// particles of those whose other three vertices share another face's
    /// tag left coarse cells to the α-shape, 1.3% of the volume in one
    /// remesh (tests/data/slice_side_plane_3d.txt).
    template <int dim>
    void
    choose_flat_boundary_sliver_nodes(RemeshState<dim> &s, std::vector<char> &removed,
                                      std::vector<unsigned int> &victims)
    {
      const auto             &tags = s.cloud.boundary_tags;
      const VictimChoice<dim> choice(s);
      for (unsigned int c = 0; c < s.cells.size(); ++c)
        if (!s.in_obstacle[c] && s.is_sliver(c) && !loses_a_node(s.cells[c], removed))
          for (unsigned int i = 0; i <= dim; ++i)
            {
              const unsigned int apex   = s.cells[c][i];
              std::uint64_t      common = ~std::uint64_t(0);
              for (unsigned int j = 0; j <= dim; ++j)
                if (j != i)
                  common &= tags[s.cells[c][j]];
              if (common == 0 || (tags[apex] & common) != 0 || !choice.may_go(apex) ||
                  !is_flat_because_of(s, c, i))
                continue;
              removed[apex] = 1;
              victims.push_back(apex);
              ++s.report.removed_sliver;
              break;
            }
    }
  } // namespace

  template <int dim>
  void
  run_quality_control(RemeshState<dim> &s)
  {
    std::vector<char>         removed;
    std::vector<unsigned int> victims;
    for (unsigned int iteration = 0; iteration < s.parameters.max_quality_iterations; ++iteration)
      {
        classify_simplices(s);
        ++s.report.quality_iterations;
        removed.assign(s.cloud.size(), 0);
        victims.clear();
        choose_short_edge_nodes(s, removed, victims);
        if constexpr (dim == 3)
          choose_flat_boundary_sliver_nodes(s, removed, victims);
        choose_sliver_nodes(s, removed, victims);
        if (victims.empty())
          return;
        for (const unsigned int v : victims)
          s.alive[v] = 0;
        s.triangulate(s.cloud.size());
      }
    classify_simplices(s);
  }

  template void run_quality_control(RemeshState<2> &);
  template void run_quality_control(RemeshState<3> &);
} // namespace pfem_cut::remeshing
