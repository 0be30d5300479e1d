#pragma once
#include <deal.II/grid/tria.h>

#include <pfem_cut/contact/rigid_tool.h>

namespace pfem_cut
{
  using namespace dealii;

  /**
   * Deformed chip thickness t_c of an orthogonal cut, measured on the mesh
   * across the chip's own centre line, so that a curled chip measures as
   * one straight (doc/cutting.md, "Chip thickness"):
   *  1. the chip boundary is the longest stretch of the mesh boundary above
   *     y = surface_y + t_u/2 (t_u = surface_y − tool tip height, the uncut
   *     thickness): from the root on the rake side, around the free end, to
   *     the root on the back side;
   *  2. it is split at the free end into the rake side and the back side,
   *     by a zipper that walks from the two roots along the chip;
   *  3. the local thickness at a vertex of either side is its distance to
   *     the other side, where that side lies across from it (the nearest
   *     point is not the other side's root or free-end vertex);
   *  4. t_c is the median of these over the root half of each side (by
   *     length along it): the chip formed last, by the cut as it is; the
   *     older half holds the chip of the tool's entry, which thins to
   *     nothing at the free end.
   * The chip compression ratio is t_c / t_u. Returns NaN if there is no chip
   * (fewer than three stations) and in 3D (not measured there). A chip
   * curled down to below surface_y + t_u/2 is measured up to there.
   */
  template <int dim>
  double chip_thickness(const Triangulation<dim> &tria, const RigidTool<dim> &tool, double t, double surface_y);
} // namespace pfem_cut
