#pragma once

#include <deal.II/numerics/data_out.h>

#include <pfem_cut/mechanics/mixed_mechanics.h>
#include <pfem_cut/thermal/heat_equation.h>

#include <memory>
#include <vector>

namespace pfem_cut
{
  /**
   * The isothermal staggered split of Section 2.3, packaged for the time loop:
   *
   *   StaggeredThermal<dim> thermal(params, mechanics, tria, isothermal_T);
   *   loop: mechanics.solve_step(...);  // at θ_n (frozen temperature)
   *         mechanics.commit();        // mesh → x_{n+1}
   *         thermal.step(dt);          // D = χσ_yξ̇ (Eq. 5) → θ_{n+1}
   *   after a remesh (tria rebuilt, mechanics.setup(tria) done):
   *         thermal.remeshed(new_vertex_temperature);
   *
   * "Model only what a scene needs": when ThermalParameters::enabled is false
   * this object creates no DoFHandler, no matrix and no temperature vector;
   * the mechanics sees the uniform isothermal temperature, step() does
   * nothing and add_output() adds nothing.
   *
   * The vertex temperature vector is owned here and handed to the mechanics
   * by pointer (MixedMechanics::set_temperature), so the temperature of the
   * last step feeds the next mechanical step (temperature-dependent yield).
   */
  template <int dim>
  class StaggeredThermal
  {
  public:
    StaggeredThermal(const ThermalParameters &parameters, MixedMechanics<dim> &mechanics,
                     const Triangulation<dim> &tria, double isothermal_temperature);

    bool enabled() const { return heat != nullptr; }

    /// The thermal half-step after mechanics.commit(): heat source from the
    /// committed states, backward Euler on the current mesh. Leaves θ
    /// unchanged and returns converged = false if Newton fails. Disabled:
    /// returns a converged report with zero iterations.
    ThermalReport step(double dt);

    /// After a remesh: the new triangulation (same object as at construction,
    /// rebuilt) has `temperature.size()` vertices, whose temperatures the
    /// particles carried over. Re-distributes the DoFs and re-attaches the
    /// temperature to the mechanics (whose setup() must have been called).
    void remeshed(std::vector<double> temperature);

    /// θ per triangulation vertex (empty when disabled).
    const std::vector<double> &vertex_temperature() const { return theta; }
    std::vector<double>       &vertex_temperature() { return theta; }

    /// max θ over the vertices (the isothermal temperature when disabled).
    double max_temperature() const;

    /// Sums over the converged steps of the ThermalReport energy terms
    /// [J, or J/m per unit thickness in 2D]: the plastic heat of Eq. 5, and
    /// the part of it kept out because it would have heated nodes past
    /// T_melt (source clip plus post-solve guard; melting_temperature()).
    double plastic_heat_generated() const { return heat_generated; }
    double plastic_heat_clipped_at_melting() const { return heat_clipped; }
    /// The guard's share of plastic_heat_clipped_at_melting().
    double heat_removed_above_melting() const { return heat_removed; }

    /// Adds the nodal field "temperature" [K] to `data_out` (nothing when
    /// disabled). The data stays valid until the next call or step().
    void add_output(DataOut<dim> &data_out) const;

    const HeatEquation<dim> *heat_equation() const { return heat.get(); }
    HeatEquation<dim>       *heat_equation() { return heat.get(); }

  private:
    /// Adds a converged report's energy terms to the sums.
    ThermalReport account(const ThermalReport &report);

    const ThermalParameters            &parameters;
    MixedMechanics<dim>                &mechanics;
    const Triangulation<dim>           &tria;
    double                              isothermal_temperature;
    std::unique_ptr<HeatEquation<dim>>  heat;
    std::vector<double>                 theta;
    double                              heat_generated = 0, heat_clipped = 0, heat_removed = 0;
    mutable dealii::Vector<double>      output_vector;
  };
} // namespace pfem_cut
