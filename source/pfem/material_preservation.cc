// The material-preserving rule of the α-shape (doc/pfem.md, "Material that
// grew").
#include <deal.II/base/exceptions.h>

#include <pfem_cut/pfem/material_preservation.h>
#include <pfem_cut/pfem/node_removal.h>

#include <algorithm>
#include <string>

namespace pfem_cut::remeshing
{
  namespace
  {
    /// Point location in the previous mesh (ParticleCloud::previous_cells)
    /// by bounding boxes, made at the first query: most remeshes have no
    /// candidate, and the candidates are few.
    template <int dim>
    class PreviousMesh
    {
    public:
      explicit PreviousMesh(const ParticleCloud<dim> &input)
        : x(input.positions)
        , cells(input.previous_cells)
        , n_cells(cells.size() / (dim + 1))
      {
        AssertThrow(cells.size() % (dim + 1) == 0,
                    ExcMessage("Remesher: previous_cells holds " + std::to_string(cells.size()) +
                               " indices, not a multiple of dim+1"));
      }

      bool
      contains(const Point<dim> &p)
      {
        if (box.empty())
          make_boxes();
        Simplex<dim> s;
        for (unsigned int k = 0; k < n_cells; ++k)
          {
            bool in_box = true;
            for (unsigned int d = 0; d < dim && in_box; ++d)
              in_box = p[d] >= box[k][0][d] && p[d] <= box[k][1][d];
            if (!in_box)
              continue;
            for (unsigned int v = 0; v <= dim; ++v)
              s[v] = x[cells[k * (dim + 1) + v]];
            if (remeshing::contains<dim>(s, p, 1e-12))
              return true;
          }
        return false;
      }

    private:
      void
      make_boxes()
      {
        box.resize(n_cells);
        for (unsigned int k = 0; k < n_cells; ++k)
          {
            box[k] = {{x[cells[k * (dim + 1)]], x[cells[k * (dim + 1)]]}};
            for (unsigned int v = 1; v <= dim; ++v)
              for (unsigned int d = 0; d < dim; ++d)
                {
                  const double xv = x[cells[k * (dim + 1) + v]][d];
                  box[k][0][d]    = std::min(box[k][0][d], xv);
                  box[k][1][d]    = std::max(box[k][1][d], xv);
                }
          }
      }

      const std::vector<Point<dim>>          &x;
      const std::vector<unsigned int>        &cells;
      const unsigned int                      n_cells;
      std::vector<std::array<Point<dim>, 2>> box;
    };

    /// A particle at the centroid of every simplex that the α test removed
    /// (not as a sliver, nor for the obstacle) inside the previous mesh.
    /// Slivers carry no volume (e.g. three nearly collinear particles of a
    /// flat surface, whose centroid lies on the old boundary): they go.
    template <int dim>
    NewParticles<dim>
    grown_material_particles(const RemeshState<dim> &s, PreviousMesh<dim> &previous)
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
          if (!previous.contains(p))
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
    if (s.input.previous_cells.empty())
      return;
    PreviousMesh<dim> previous(s.input);
    for (unsigned int round = 0; round < 3; ++round)
      {
        const NewParticles<dim> add = grown_material_particles(s, previous);
        if (add.points.empty())
          return;
        s.report.inserted_preserving += s.insert(add);
        run_quality_control(s);
      }
  }

  template void preserve_grown_material(RemeshState<2> &);
  template void preserve_grown_material(RemeshState<3> &);
} // namespace pfem_cut::remeshing
