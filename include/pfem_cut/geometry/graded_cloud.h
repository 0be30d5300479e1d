#pragma once

#include <pfem_cut/geometry/simplex_mesh.h>

#include <vector>

namespace pfem_cut
{
  /**
   * A box filled with particles that are as fine as the lattice inside a
   * region and coarser away from it: nested lattices of spacings h0·2^ℓ
   * (h0 the lattice spacing of each axis), where a lattice node is kept if
   * its own level (how many times its index offset from the region's
   * centre node halves in every axis) reaches the level the target spacing
   * asks for there,
   *   h(x) = min(h_max, h0 + rate · dist(x, region)),  ℓ(x) = ⌊log₂(h(x)/h0)⌋.
   * Nodes on a box face count only their indices along the face, so every
   * face stays covered; the corners are always kept. A node closer to a box
   * face than half its level's spacing is dropped, so that no thin strip of
   * cells forms where the face does not fall on a coarse lattice line.
   * The particles are Delaunay-triangulated (their convex hull is the box).
   * 2D only: the cube lattice is degenerate for a 3D Delaunay triangulation.
   */
  struct GradedBox
  {
    std::vector<double>       lower, upper;
    std::vector<unsigned int> subdivisions;
    /// The fine region's lower and upper corner.
    std::vector<double>       fine_lower, fine_upper;
    double                    rate = 0.5;
    /// 0: no bound but the box.
    double                    max_spacing = 0;
  };

  /// The graded cloud's particles, in lattice order.
  std::vector<Point<2>>
  graded_box_particles(const GradedBox &box);

  /// The graded cloud's Delaunay mesh (boundary faces not yet set).
  SimplexMesh<2>
  graded_box_mesh(const GradedBox &box);
} // namespace pfem_cut
