#pragma once
// Quality control of Section 3.1 by node removal: one node of every too
// short edge and of every interior sliver. Internal to the remesher.

#include <pfem_cut/pfem/remesh_state.h>

namespace pfem_cut::remeshing
{
  /// Classifies the current triangulation (α-shape), removes one node of
  /// every too short edge and of every interior sliver, triangulates the
  /// survivors again and repeats until no node goes (at most
  /// max_quality_iterations passes); leaves the classification of the
  /// final triangulation in the state. The paper updates the mesh locally;
  /// here the Delaunay triangulation of the survivors is rebuilt from
  /// scratch (O(N log N), a few passes at most) because CGAL's vertex
  /// removal is not bit-reproducible between runs.
  template <int dim>
  void
  run_quality_control(RemeshState<dim> &state);
} // namespace pfem_cut::remeshing
