// The material-preserving rule of the α-shape (doc/pfem.md, "Material that
// grew").
#include <pfem_cut/pfem/material_preservation.h>
#include <pfem_cut/pfem/node_removal.h>

#include <algorithm>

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
          Point<dim> p;
          for (const unsigned int v : s.cells[c])
            p += s.cloud.positions[v] / double(dim + 1);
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
  } // namespace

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

  template void preserve_grown_material(RemeshState<2> &);
  template void preserve_grown_material(RemeshState<3> &);
} // namespace pfem_cut::remeshing
