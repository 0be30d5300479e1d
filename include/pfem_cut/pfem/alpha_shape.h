#pragma once
// The α-shape of Section 3.1: classifies the simplices of the current
// Delaunay triangulation into material and gaps. Internal to the remesher.

#include <pfem_cut/pfem/remesh_state.h>

namespace pfem_cut::remeshing
{
  /// Reads the simplices of state.delaunay and fills the classification
  /// arrays of the state (geometry, h, keep, in_obstacle, on_boundary):
  ///  - h_p (local mean nodal spacing at particle p) = the smallest mean
  ///    edge length of the simplices around p. The mean edge length of a
  ///    simplex follows anisotropic stretching; taking the smallest around p
  ///    ignores the long simplices that span a gap or a concavity, which
  ///    would otherwise inflate h right where the α-shape must cut.
  ///  - h_K = largest h_p over the vertices of K. The largest, not the mean:
  ///    next to a refined region some vertices of a coarse simplex have a
  ///    small h_p, and the mean would cut coarse material away; a simplex
  ///    that spans a gap has *all* its vertices on the gap faces, so the
  ///    largest still measures the spacing there.
  ///  - 3D: slivers among the simplices that pass the radius test are first
  ///    removed by edge removal (sliver_edge_removal.h).
  ///  - K is removed if R_K > α h_K, or if it is a sliver, *and* it is
  ///    connected to the outside through removed simplices (flood fill from
  ///    the convex hull): the α-shape cuts the boundary in from outside and
  ///    never opens spurious voids inside the material. Simplices reaching
  ///    into the obstacle are removed whatever their size.
  template <int dim>
  void
  classify_simplices(RemeshState<dim> &state);
} // namespace pfem_cut::remeshing
