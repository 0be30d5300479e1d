#pragma once
// h-adaptivity by equidistribution of the plastic power (Section 3.2):
// particles inserted into elements with P_K > TOL, removed where all
// elements around carry far less. Internal to the remesher.

#include <pfem_cut/pfem/remesh_state.h>

namespace pfem_cut::remeshing
{
  /// P_K = ∫_K σ_y ξ̇ dV with the P1 nodal density `plastic_power_field`.
  /// Every kept element with P_K > TOL and a mean edge above the minimum
  /// size gets a particle (RemeshParameters::insertion_rule); every
  /// interior untagged particle whose elements all carry P_K < factor·TOL
  /// (and would stay below the maximum size once merged) is removed; then
  /// the quality control runs again.
  template <int dim>
  void
  refine_and_coarsen(RemeshState<dim> &state, unsigned int plastic_power_field);
} // namespace pfem_cut::remeshing
