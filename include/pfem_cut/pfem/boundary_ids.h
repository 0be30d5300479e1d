#pragma once
// Boundary ids of the new mesh from the particles' initial-geometry tags
// (Section 3.1: the boundary particles change at every remesh, the rules
// that apply to them do not). Internal to the remesher.

#include <deal.II/base/types.h>

#include <pfem_cut/geometry/simplex_mesh.h>

#include <cstdint>
#include <vector>

namespace pfem_cut::remeshing
{
  /// Each boundary face gets face_boundary_id() of the tags its vertices
  /// share (the free-surface id if none); 3D faces whose vertices share two
  /// or more tags are then resolved by their neighbours.
  template <int dim>
  void
  assign_boundary_ids(SimplexMesh<dim>                 &mesh,
                      const std::vector<std::uint64_t> &tags,
                      types::boundary_id                free_surface_id);
} // namespace pfem_cut::remeshing
