// The boundary conditions of the column under its own weight, shared by the
// mechanics tests: base (box id 2) fixed, sides on rollers (the normal
// component of ids 2d and 2d+1, d ≠ 1, fixed), top (id 3) free, body force
// −ρg along y.
#pragma once

#include <pfem_cut/mechanics/boundary_conditions.h>

#include <array>

template <int dim>
pfem_cut::MechanicalBoundaryConditions<dim>
column_conditions(double rho_g)
{
  pfem_cut::MechanicalBoundaryConditions<dim> bc;
  std::array<bool, dim>                       all;
  all.fill(true);
  bc.fixed[2] = all;
  for (unsigned int d = 0; d < dim; ++d)
    if (d != 1)
      {
        std::array<bool, dim> normal{};
        normal[d]           = true;
        bc.fixed[2 * d]     = normal;
        bc.fixed[2 * d + 1] = normal;
      }
  bc.body_force[1] = -rho_g;
  return bc;
}
