#pragma once

#include <pfem_cut/core/run_parameters.h>
#include <pfem_cut/geometry/simplex_mesh.h>
#include <pfem_cut/mechanics/boundary_conditions.h>
#include <pfem_cut/pfem/remesh_parameters.h>
#include <pfem_cut/thermal/thermal_parameters.h>

namespace pfem_cut
{
  /**
   * Every boundary id a parameter refers to (Boundary conditions/Fixed,
   * Velocity, Traction, Reaction boundaries; Thermal/Prescribed temperature,
   * Prescribed flux, Convection; Validation/Boundary id for a reaction) must
   * be carried by a face of the initial mesh: a condition on an id no face
   * has would act nowhere. With remeshing, the free-surface id
   * (Remeshing/Free surface id) is accepted too, since the faces that
   * remeshing creates carry it. Throws InputError naming the parameter, the
   * id and the ids that exist.
   */
  template <int dim>
  void check_boundary_ids(const SimplexMesh<dim>                  &mesh,
                          const MechanicalBoundaryConditions<dim> &mechanics,
                          const ThermalParameters                 &thermal,
                          const ValidationParameters              &validation,
                          const RemeshParameters                  &remeshing);
} // namespace pfem_cut
