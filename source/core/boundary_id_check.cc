#include <pfem_cut/base/input_error.h>
#include <pfem_cut/core/boundary_id_check.h>

#include <set>
#include <string>
#include <utility>
#include <vector>

namespace pfem_cut
{
  namespace
  {
    using IdUses = std::vector<std::pair<std::string, unsigned int>>;

    template <typename Map>
    void
    add_keys(IdUses &uses, const std::string &parameter, const Map &by_id)
    {
      for (const auto &entry : by_id)
        uses.emplace_back(parameter, entry.first);
    }

    template <int dim>
    IdUses
    boundary_id_uses(const MechanicalBoundaryConditions<dim> &mechanics, const ThermalParameters &thermal,
                     const ValidationParameters &validation)
    {
      IdUses uses;
      add_keys(uses, "Boundary conditions/Fixed", mechanics.fixed);
      add_keys(uses, "Boundary conditions/Velocity", mechanics.velocity);
      add_keys(uses, "Boundary conditions/Traction", mechanics.traction);
      for (const unsigned int id : mechanics.reaction_ids)
        uses.emplace_back("Boundary conditions/Reaction boundaries", id);
      if (thermal.enabled)
        {
          add_keys(uses, "Thermal/Prescribed temperature", thermal.prescribed_temperature);
          add_keys(uses, "Thermal/Prescribed flux", thermal.prescribed_flux);
          add_keys(uses, "Thermal/Convection", thermal.convection);
        }
      if (validation.quantity == "reaction")
        uses.emplace_back("Validation/Boundary id", validation.boundary_id);
      return uses;
    }

    std::string
    id_list(const std::set<unsigned int> &ids)
    {
      std::string text;
      for (const unsigned int id : ids)
        text += (text.empty() ? "" : ", ") + std::to_string(id);
      return text.empty() ? "none" : text;
    }
  } // namespace

  template <int dim>
  void
  check_boundary_ids(const SimplexMesh<dim>                  &mesh,
                     const MechanicalBoundaryConditions<dim> &mechanics,
                     const ThermalParameters                 &thermal,
                     const ValidationParameters              &validation,
                     const RemeshParameters                  &remeshing)
  {
    std::set<unsigned int> existing;
    for (const auto &face : mesh.boundary_faces)
      existing.insert(face.id);
    const bool free_surface = remeshing.interval > 0;
    for (const auto &[parameter, id] : boundary_id_uses(mechanics, thermal, validation))
      require_input(existing.count(id) > 0 || (free_surface && id == remeshing.free_surface_id), parameter,
                    "boundary id " + std::to_string(id) + " is on no face of the initial mesh (its ids: " +
                      id_list(existing) +
                      (free_surface ? "; free surface after remeshing: " + std::to_string(remeshing.free_surface_id) :
                                      std::string()) +
                      ")");
  }

  template void check_boundary_ids(const SimplexMesh<2> &, const MechanicalBoundaryConditions<2> &,
                                   const ThermalParameters &, const ValidationParameters &,
                                   const RemeshParameters &);
  template void check_boundary_ids(const SimplexMesh<3> &, const MechanicalBoundaryConditions<3> &,
                                   const ThermalParameters &, const ValidationParameters &,
                                   const RemeshParameters &);
} // namespace pfem_cut
