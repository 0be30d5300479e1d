#pragma once
// Bodies: connected components of the kept simplices through faces; they
// detect a chip that separates (Section 3.1). Internal to the remesher.

#include <pfem_cut/pfem/remesh_state.h>

#include <vector>

namespace pfem_cut::remeshing
{
  /// The bodies of the α-shape, with those below min_cells_per_body dropped.
  struct Bodies
  {
    /// Per simplex of the state: its body among the kept ones, 0-based in
    /// order of the first simplex; invalid_unsigned_int if not kept or in a
    /// dropped body.
    std::vector<unsigned int> cell_body;
    unsigned int              n_bodies = 0;
    /// Per particle: a vertex of a simplex in a dropped body.
    std::vector<char> in_dropped_body;
  };

  /// Labels the bodies of the kept simplices and drops the small ones
  /// (keep = 0 for their simplices): a lone cell would make the stiffness
  /// singular.
  template <int dim>
  Bodies
  find_bodies(RemeshState<dim> &state);
} // namespace pfem_cut::remeshing
