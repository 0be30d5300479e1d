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

  /**
   * P1 values on face `f` of an affine simplex cell (a deal.II cell
   * iterator) at the points of `rule`, a rule on the reference
   * (dim−1)-simplex such as QGaussSimplex<dim−1>(2): N[q][a] for the cell's
   * vertex a (0 at the vertex opposite the face) and JxW[q] = w_q |F| / Σw.
   * N and JxW must hold rule.size() entries. Replaces FEFaceValues, whose
   * reinit() allocates on every face (MappingFE's support points, deal.II
   * 9.4; tests/hot_loop_allocations.cc).
   */
  template <int dim, class CellIterator>
  void
  p1_face_values(const CellIterator                       &cell,
                 const unsigned int                        f,
                 const Quadrature<dim - 1>                &rule,
                 std::vector<std::array<double, dim + 1>> &N,
                 std::vector<double>                      &JxW)
  {
    const auto face = cell->face(f);
    // Cell vertex of each face vertex.
    std::array<unsigned int, dim> vertex_of{};
    for (unsigned int k = 0; k < dim; ++k)
      for (unsigned int a = 0; a <= dim; ++a)
        if (cell->vertex_index(a) == face->vertex_index(k))
          vertex_of[k] = a;
    double measure = 0;
    if constexpr (dim == 2)
      measure = (face->vertex(1) - face->vertex(0)).norm();
    else if constexpr (dim == 3)
      measure = 0.5 * cross_product_3d(face->vertex(1) - face->vertex(0), face->vertex(2) - face->vertex(0)).norm();
    double weight_sum = 0;
    for (unsigned int q = 0; q < rule.size(); ++q)
      weight_sum += rule.weight(q);
    for (unsigned int q = 0; q < rule.size(); ++q)
      {
        N[q].fill(0.0);
        double sum = 0;
        for (unsigned int d = 0; d + 1 < dim; ++d)
          {
            N[q][vertex_of[d + 1]] = rule.point(q)[d];
            sum += rule.point(q)[d];
          }
        N[q][vertex_of[0]] = 1.0 - sum;
        JxW[q]             = rule.weight(q) * measure / weight_sum;
      }
  }
} // namespace pfem_cut
