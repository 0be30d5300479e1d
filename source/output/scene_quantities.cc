#include <pfem_cut/output/scene_quantities.h>

#include <cmath>

namespace pfem_cut
{
  template <int dim>
  double
  validation_value(const ValidationParameters       &validation,
                   const Triangulation<dim>          &tria,
                   const std::vector<Tensor<1, dim>> &displacement,
                   const MixedMechanics<dim>         &mechanics)
  {
    if (validation.quantity == "point displacement")
      {
        Point<dim> target;
        for (unsigned int d = 0; d < dim; ++d)
          target[d] = validation.point[d];
        // The vertex that started nearest to the point (positions move).
        double       best     = 1e300;
        unsigned int best_v   = 0;
        const auto  &vertices = tria.get_vertices();
        for (unsigned int v = 0; v < vertices.size(); ++v)
          {
            const double d = (vertices[v] - displacement[v]).distance(target);
            if (d < best)
              best = d, best_v = v;
          }
        return validation.scale * displacement[best_v][validation.component];
      }
    if (validation.quantity == "reaction")
      return validation.scale * mechanics.reaction(validation.boundary_id)[validation.component];
    return 0.0;
  }

  template <int dim>
  double
  pressure_roughness(const Triangulation<dim> &tria, const std::vector<double> &p)
  {
    std::vector<double> sum(p.size(), 0.0), count(p.size(), 0.0);
    for (const auto &cell : tria.active_cell_iterators())
      for (const unsigned int a : cell->vertex_indices())
        for (const unsigned int b : cell->vertex_indices())
          if (a != b)
            {
              sum[cell->vertex_index(a)] += p[cell->vertex_index(b)];
              count[cell->vertex_index(a)] += 1;
            }
    double dev2 = 0, p2 = 0;
    for (unsigned int v = 0; v < p.size(); ++v)
      if (count[v] > 0)
        {
          dev2 += std::pow(p[v] - sum[v] / count[v], 2);
          p2 += p[v] * p[v];
        }
    return p2 > 0 ? std::sqrt(dev2 / p2) : 0.0;
  }

  float
  cell_von_mises(const ConstitutiveModel &model, const MaterialState *states, unsigned int n_q_points)
  {
    // von Mises of the Cauchy stress: √(3/2)|s|/J, s the model's own deviatoric Kirchhoff stress.
    float von_mises = 0;
    for (unsigned int q = 0; q < n_q_points; ++q)
      von_mises += std::sqrt(1.5) * model.deviatoric_stress(states[q]).norm() / states[q].J / n_q_points;
    return von_mises;
  }

  template double validation_value(const ValidationParameters &, const Triangulation<2> &,
                                   const std::vector<Tensor<1, 2>> &, const MixedMechanics<2> &);
  template double validation_value(const ValidationParameters &, const Triangulation<3> &,
                                   const std::vector<Tensor<1, 3>> &, const MixedMechanics<3> &);
  template double pressure_roughness(const Triangulation<2> &, const std::vector<double> &);
  template double pressure_roughness(const Triangulation<3> &, const std::vector<double> &);
} // namespace pfem_cut
