#pragma once

#include <deal.II/base/parameter_handler.h>
#include <deal.II/base/tensor.h>

#include <algorithm>
#include <map>
#include <string>
#include <vector>

namespace pfem_cut
{
  using namespace dealii;

  /**
   * Boundary conditions of the mechanical problem, by boundary id
   * (Eq. 2): fixed components, prescribed velocities (Γ_D) and tractions
   * (Γ_N, a dead load per unit area of the configuration at t_n), plus an
   * optional body force. "subsection Boundary conditions".
   */
  template <int dim>
  struct MechanicalBoundaryConditions
  {
    /// id → fixed components (mask).
    std::map<unsigned int, std::array<bool, dim>> fixed;
    /// id → (mask, velocity) of prescribed-velocity components [m/s].
    std::map<unsigned int, std::pair<std::array<bool, dim>, Tensor<1, dim>>> velocity;
    /// id → traction [Pa].
    std::map<unsigned int, Tensor<1, dim>> traction;
    /// Tractions grow linearly from 0 to full over this time (0 = at once).
    double traction_ramp_time = 0;
    /// Load factor of the tractions at time t.
    double traction_factor(double t) const
    {
      return traction_ramp_time > 0 ? std::min(t / traction_ramp_time, 1.0) : 1.0;
    }
    /// Body force per unit volume ρb [N/m³].
    Tensor<1, dim> body_force;
    /// Ids whose reaction force is written to the statistics.
    std::vector<unsigned int> reaction_ids;

    static void declare_parameters(ParameterHandler &prm);
    void        parse_parameters(ParameterHandler &prm);
  };
} // namespace pfem_cut
