#pragma once

#include <deal.II/base/quadrature_lib.h>
#include <deal.II/grid/tria.h>

#include <pfem_cut/constitutive/material_state.h>
#include <pfem_cut/pfem/particle_cloud.h>

#include <string>
#include <vector>

namespace pfem_cut
{
  using namespace dealii;

  /**
   * Transfer of the internal variables between quadrature points and
   * particles (Section 3, points 2 and 6). The quadrature must be the one of
   * MixedMechanics (QGaussSimplex<dim>(2)); states are indexed
   * cell->active_cell_index() * n_q + q. Cells are affine P1 simplices, so
   * no FEValues is needed: x_q = Σ_v N_v(x̂_q) x_v and JxW_q = w_q |K| / |K̂|.
   */
  namespace transfer
  {
    /// Gauss → node smoothing rule.
    enum class Smoothing
    {
      /// Vertex value = value at the vertex of the linear function that fits
      /// the Gauss values of the vertex patch best in the JxW-weighted least-
      /// squares sense. Its constant part alone is the volume-weighted mean;
      /// the linear part makes it exact for linear fields (also at boundary
      /// vertices). Bounds are restored afterwards.
      volume_weighted_linear_fit,
      /// Vertex value = Σ JxW s_q / Σ JxW over the patch: bounded
      /// (a convex combination), but only first-order accurate.
      volume_weighted_average
    };

    /// Nodal field names written by smooth_to_vertices(), in this order:
    /// be_xx be_yy be_zz be_xy be_xz be_yz J xi xi_rate yield_stress
    /// plastic_power. The last one is σ_y ξ̇ smoothed as such (the
    /// refinement indicator of Section 3.2).
    const std::vector<std::string> &material_field_names();
    constexpr unsigned int n_material_fields = 11;
    /// Index of plastic_power within material_field_names().
    constexpr unsigned int plastic_power_offset = 10;

    /**
     * Smooths the states to the vertices of `tria` and stores them in
     * `cloud` (fields added if missing; cloud.size() must equal
     * tria.n_vertices()). Afterwards b̄ᵉ is symmetric positive definite with
     * det b̄ᵉ = 1 (a fitted b̄ᵉ that is not SPD falls back to the average),
     * ξ, ξ̇, σ_y, plastic power ≥ 0 and J > 0.
     * Returns the index of the first field (be_xx).
     */
    template <int dim>
    unsigned int smooth_to_vertices(const Triangulation<dim>         &tria,
                                    const Quadrature<dim>            &quadrature,
                                    const std::vector<MaterialState> &states,
                                    ParticleCloud<dim>               &cloud,
                                    Smoothing method = Smoothing::volume_weighted_linear_fit);

    /**
     * P1 interpolation of the material fields of `cloud` (vertex k of the new
     * `tria` = particle k) to the quadrature points of the new mesh; b̄ᵉ
     * renormalised to det = 1. `states` is resized.
     */
    template <int dim>
    void interpolate_to_quadrature(const Triangulation<dim>   &tria,
                                   const Quadrature<dim>      &quadrature,
                                   const ParticleCloud<dim>   &cloud,
                                   std::vector<MaterialState> &states);

    /// Generic P1 interpolation of nodal field f to every quadrature point.
    template <int dim>
    std::vector<double> interpolate_field(const Triangulation<dim> &tria,
                                          const Quadrature<dim>    &quadrature,
                                          const ParticleCloud<dim> &cloud,
                                          unsigned int              f);

    /// Physical quadrature points, same indexing as the states.
    template <int dim>
    std::vector<Point<dim>> quadrature_points(const Triangulation<dim> &tria, const Quadrature<dim> &quadrature);

    /// b̄ᵉ scaled to det = 1 (requires det > 0).
    SymmetricTensor<2, 3> unimodular(const SymmetricTensor<2, 3> &b);
  } // namespace transfer
} // namespace pfem_cut
