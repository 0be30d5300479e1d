#pragma once

#include <deal.II/base/tensor.h>
#include <deal.II/grid/tria.h>

#include <pfem_cut/constitutive/constitutive_model.h>
#include <pfem_cut/constitutive/material_state.h>
#include <pfem_cut/core/run_parameters.h>
#include <pfem_cut/mechanics/mixed_mechanics.h>

#include <vector>

namespace pfem_cut
{
  /// The quantity a validation scene compares with its reference
  /// (Validation/Quantity): a displacement component at the vertex that
  /// started nearest to the point, or a reaction component; 0 for "none".
  template <int dim>
  double validation_value(const ValidationParameters        &validation,
                          const Triangulation<dim>           &tria,
                          const std::vector<Tensor<1, dim>>  &displacement,
                          const MixedMechanics<dim>          &mechanics);

  /// RMS of (p_v − mean of its edge neighbours) over RMS of p: ~h·|∇p|/|p|
  /// for a smooth field, O(1) for the checkerboard modes of unstable P1/P1.
  template <int dim>
  double pressure_roughness(const Triangulation<dim> &tria, const std::vector<double> &pressure);

  /// The von Mises stress of one cell, averaged over its `n_q_points`
  /// quadrature points (`states` points at the first).
  float cell_von_mises(const ConstitutiveModel &model, const MaterialState *states, unsigned int n_q_points);
} // namespace pfem_cut
