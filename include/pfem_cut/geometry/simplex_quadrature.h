#pragma once

#include <deal.II/base/quadrature.h>
#include <deal.II/base/tensor.h>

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

  /// The constant P1 shape gradients of an affine simplex cell (a deal.II
  /// cell iterator) in grad[0..dim], vertex order of the cell: with
  /// J_K = [x_1 − x_0, ..., x_dim − x_0], ∇N_a = row a−1 of J_K⁻¹ and
  /// ∇N_0 = −Σ_a ∇N_a. Returns det J_K (signed; |det J_K| = dim!·measure).
  template <int dim, class CellIterator, class Gradients>
  double
  p1_shape_gradients(const CellIterator &cell, Gradients &grad)
  {
    Tensor<2, dim>   jacobian;
    const Point<dim> x0 = cell->vertex(0);
    for (unsigned int d = 0; d < dim; ++d)
      for (unsigned int e = 0; e < dim; ++e)
        jacobian[d][e] = cell->vertex(e + 1)[d] - x0[d];
    const Tensor<2, dim> jacobian_inv = invert(jacobian);
    grad[0] = Tensor<1, dim>();
    for (unsigned int a = 1; a <= dim; ++a)
      {
        for (unsigned int d = 0; d < dim; ++d)
          grad[a][d] = jacobian_inv[a - 1][d];
        grad[0] -= grad[a];
      }
    return determinant(jacobian);
  }
} // namespace pfem_cut
