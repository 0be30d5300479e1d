#pragma once
// Material the α-shape would remove although it is there: simplices that
// grew inside the previous mesh ("Material that grew",
// RemeshParameters::preserve_material) and previous cells into which the
// tool has ploughed ("Material at the tool",
// RemeshParameters::keep_material_at_obstacle, doc/pfem.md) get particles
// instead. Internal to the remesher.

#include <pfem_cut/pfem/remesh_state.h>

namespace pfem_cut::remeshing
{
  /// A simplex the α test removes although its centroid lies inside the
  /// previous mesh (ParticleCloud::previous_cells of the input) is material,
  /// not a gap. It grew because the flow stretched it, e.g. on the back of
  /// the chip, where its neighbours are compressed and h_K is small;
  /// removing it carves a pocket into the surface (−1.01% of the area in one
  /// remesh, measured, doc/pfem.md). It gets a particle at its centroid,
  /// with the fields interpolated there, and the quality control runs again
  /// (up to three rounds). A weaker test, "one of its particles was interior
  /// to the previous mesh", also catches simplices outside the material
  /// next to a concave surface (the Delaunay star of a particle changes as
  /// the mesh deforms) and fills them: +4 to +9% of the area within a few
  /// hundred steps of cut2d. Does nothing without previous cells.
  template <int dim>
  void
  preserve_grown_material(RemeshState<dim> &state);

  /// A previous cell that the obstacle test removes is material into which
  /// the tool has ploughed between two particles (the penalty acts on
  /// particles, not on edges). Each of its edges whose midpoint lies deeper
  /// than the test's limit gets particles on the tool surface, enough that
  /// every piece of the chord stays within half the limit; the quality
  /// control runs again. The pieces left inside the tool are removed as
  /// before. Does nothing without an obstacle or previous cells
  /// (RemeshParameters::keep_material_at_obstacle).
  template <int dim>
  void
  keep_material_at_obstacle(RemeshState<dim> &state);
} // namespace pfem_cut::remeshing
