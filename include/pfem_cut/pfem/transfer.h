#pragma once

#include <deal.II/base/quadrature_lib.h>
#include <deal.II/grid/tria.h>

#include <pfem_cut/constitutive/constitutive_model.h>
#include <pfem_cut/mechanics/cell_partition.h>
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

    /// Name of the nodal field with the plastic power σ_y ξ̇ (the refinement
    /// indicator of Section 3.2), where the model's state layout has it.
    inline const std::string plastic_power_name = "plastic_power";

    /// Index of the plastic power field in `cloud`, or
    /// numbers::invalid_unsigned_int (no refinement indicator).
    template <int dim>
    unsigned int plastic_power_field(const ParticleCloud<dim> &cloud)
    {
      return cloud.find_field(plastic_power_name);
    }

    /**
     * Smooths the states to the vertices of `tria` and stores them in
     * `cloud` as the values of `model.state_layout()`, one nodal field per
     * value, named by StateLayout::value_names() (fields added if missing,
     * contiguous; cloud.size() must equal tria.n_vertices()). Afterwards
     * every field keeps the bounds of its StateFieldKind: an SPD tensor with
     * det = 1 (a fitted tensor that is not SPD falls back to the average),
     * positive scalars > 0 (else the average), non-negative scalars ≥ 0.
     * Returns the index of the first field.
     *
     * With a distributed `partition`, each rank fits the vertices it owns
     * and the ranks then exchange them (CellPartition::share_vertex_values):
     * every rank ends with the same fields as one rank alone.
     */
    template <int dim>
    unsigned int smooth_to_vertices(const Triangulation<dim>         &tria,
                                    const Quadrature<dim>            &quadrature,
                                    const std::vector<MaterialState> &states,
                                    const ConstitutiveModel          &model,
                                    ParticleCloud<dim>               &cloud,
                                    Smoothing method = Smoothing::volume_weighted_linear_fit,
                                    const CellPartition *partition = nullptr);

    /// Prefix of the fields with each particle's own state values, which the
    /// increment transfer keeps (ParticleStateHistory carries them).
    inline const std::string history_prefix = "particle_";

    /// history_prefix + every name of layout.value_names().
    std::vector<std::string> history_field_names(const StateLayout &layout);

    /**
     * The increment transfer (`Remeshing/State transfer = increment`): each
     * particle keeps its own state values s_p (the fields
     * history_field_names(), contiguous) and adds the smoothed change since
     * the last remesh,
     *   s_p ← s_p + fit(states)_p − fit(start)_p,
     * where `start` is the P1 interpolation of the s_p on this mesh, i.e. the
     * states the mechanics started from. The fit is linear in the values, so
     * this is the fit of the increment (as FLIP does in particle-in-cell
     * codes). The plain fit of every step (smooth_to_vertices) replaces s_p
     * by a smoothed copy of itself, which diffuses the history a little at
     * every remesh; over hundreds of remeshes the plastic strain spreads
     * into the bulk by many cell sizes (doc/pfem.md, "Transfer"). Where
     * s_p + Δ leaves a field's bounds, that field takes the plain fit. The
     * result is written to both the state fields (as smooth_to_vertices
     * adds them) and the history fields. Returns the first state field.
     */
    template <int dim>
    unsigned int smooth_increment_to_vertices(const Triangulation<dim>         &tria,
                                              const Quadrature<dim>            &quadrature,
                                              const std::vector<MaterialState> &states,
                                              const ConstitutiveModel          &model,
                                              ParticleCloud<dim>               &cloud,
                                              Smoothing method = Smoothing::volume_weighted_linear_fit,
                                              const CellPartition *partition = nullptr);

    /**
     * P1 interpolation of the state-layout fields of `cloud` (vertex k of
     * the new `tria` = particle k) to the quadrature points of the new mesh,
     * unpacked by `model`; tensors renormalised to det = 1, non-negative
     * scalars clipped at 0. `states` is resized.
     */
    template <int dim>
    void interpolate_to_quadrature(const Triangulation<dim>   &tria,
                                   const Quadrature<dim>      &quadrature,
                                   const ParticleCloud<dim>   &cloud,
                                   const ConstitutiveModel    &model,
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
