#pragma once
#include <deal.II/grid/tria.h>

#include <pfem_cut/contact/rigid_tool.h>

namespace pfem_cut
{
  using namespace dealii;

  /**
   * Deformed chip thickness t_c of an orthogonal cut, measured on the mesh:
   * from the point of the rake face one uncut thickness t_u above the
   * original free surface (y = surface_y), along the rake face's outward
   * normal, the length of the first stretch of material (boundary crossings
   * of the ray with the mesh's boundary faces). The chip compression ratio is
   * t_c / t_u. Returns NaN if the ray meets no material (no chip yet, or a
   * chip curled away from the rake face at that height) and in 3D (not
   * measured there).
   */
  template <int dim>
  double chip_thickness(const Triangulation<dim> &tria, const RigidTool<dim> &tool, double t, double surface_y);
} // namespace pfem_cut
