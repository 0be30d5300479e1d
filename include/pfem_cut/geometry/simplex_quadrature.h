#pragma once

#include <deal.II/base/quadrature.h>

#include <array>
#include <vector>

namespace pfem_cut
{
  using namespace dealii;

  /// P1 shape values on the reference simplex at the points of `rule`:
  /// N_0 = 1 − Σx̂, N_{d+1} = x̂_d (deal.II's vertex order of the reference
  /// triangle/tetrahedron). On an affine simplex these are the shape values
  /// at the mapped points, so no FEValues is needed.
  template <int dim>
  std::vector<std::array<double, dim + 1>>
  p1_shape_table(const Quadrature<dim> &rule)
  {
    std::vector<std::array<double, dim + 1>> N(rule.size());
    for (unsigned int q = 0; q < rule.size(); ++q)
      {
        double sum = 0;
        for (unsigned int d = 0; d < dim; ++d)
          {
            N[q][d + 1] = rule.point(q)[d];
            sum += rule.point(q)[d];
          }
        N[q][0] = 1.0 - sum;
      }
    return N;
  }

} // namespace pfem_cut
