#pragma once
// 3D: slivers of the Delaunay triangulation removed by edge removal instead
// of node removal (doc/pfem.md). Internal to the remesher.

#include <deal.II/base/point.h>

#include <array>
#include <vector>

namespace pfem_cut::remeshing
{
  using namespace dealii;

  /// Slivers of a 3D Delaunay mesh removed by *edge removal* (Shewchuk's
  /// flip generalising the 3-2 flip) instead of node removal.
  ///
  /// Why: the particles of a structured 3D lattice are co-spherical in
  /// groups of eight; once they move a little, the Delaunay triangulation
  /// of the nearly co-spherical sets contains flat tetrahedra spanning four
  /// nearly co-planar, co-circular particles (a lattice square or a
  /// diagonal rectangle). They are Delaunay (small circumradius), so no
  /// radius test sees them, and removing a node for each removed 24% of the
  /// particles of a 3D cutting block in six remeshes. The neighbourhood of
  /// such a sliver can always be tetrahedralised well: the sliver is only
  /// the Delaunay tie-break between two diagonals.
  ///
  /// Called before the α-shape with keep = "passes the radius test". For
  /// a kept sliver, each of its six edges (a, b) whose ring is closed and
  /// kept is tried: the ring r_0 … r_{m-1} of vertices around it (m ≤ 8) is
  /// triangulated optimally (dynamic programming over the polygon
  /// triangulations, maximising the smallest tet_quality) and the m tets
  /// around (a, b) are replaced by 2(m−2) tets (a, T), (b, T). The best edge
  /// is used if its worst new tet is no sliver. The outer faces of the ring
  /// are unchanged, so the covered volume is exactly the same, the boundary
  /// and the α-shape are untouched, no particle is removed. Slivers it
  /// cannot fix keep the node removal (the paper's rule, Section 3.1). A
  /// sliver whose neighbours were changed in this call waits for the next
  /// call. Deterministic (index order).
  ///
  /// Input: cells, their neighbours (−1 = hull) and keep flags. Output:
  /// the new cells (old kept order with the removed ones dropped, new ones
  /// appended), their neighbours rebuilt from shared faces, keep, and for
  /// every output cell its index in the input (−1: new). Returns the
  /// number of slivers removed.
  unsigned int
  remove_slivers_by_edge_removal(const std::vector<Point<3>>             &x,
                                 std::vector<std::array<unsigned int, 4>> &cells,
                                 std::vector<std::array<int, 4>>          &nbr,
                                 std::vector<char>                        &keep,
                                 std::vector<int>                         &origin,
                                 double                                    sliver_factor);
} // namespace pfem_cut::remeshing
