#include <pfem_cut/thermal/melting_temperature.h>
#include <pfem_cut/thermal/staggered_thermal.h>

#include <algorithm>

namespace pfem_cut
{
  template <int dim>
  StaggeredThermal<dim>::StaggeredThermal(const ThermalParameters &parameters, MixedMechanics<dim> &mechanics,
                                          const Triangulation<dim> &tria, double isothermal_temperature)
    : parameters(parameters)
    , mechanics(mechanics)
    , tria(tria)
    , isothermal_temperature(isothermal_temperature)
  {
    if (!parameters.enabled)
      {
        mechanics.set_temperature(nullptr, isothermal_temperature);
        return;
      }
    heat = std::make_unique<HeatEquation<dim>>(parameters);
    // No particle past the melting point, with either heat-source option
    // (doc/thermal.md, "Bound at the melting temperature").
    heat->set_melting_temperature(melting_temperature(mechanics.constitutive_model()));
    // The cells of the mechanics' partition: each rank integrates the heat
    // equation on the cells whose material points it updates.
    heat->set_cell_partition(&mechanics.cell_partition());
    heat->setup(tria);
    theta.assign(tria.n_vertices(), parameters.initial_temperature);
    mechanics.set_temperature(&theta, parameters.initial_temperature);
  }

  template <int dim>
  ThermalReport
  StaggeredThermal<dim>::step(double dt)
  {
    if (!heat)
      {
        ThermalReport r;
        r.converged = true;
        return r;
      }
    // Eq. 5 from the committed (converged) states (Section 2.3): ξ and ξ̇
    // of the mechanical step; σ_y at θ_{n+1} (backward Euler) or at θ_n.
    const double chi = parameters.taylor_quinney;
    if (parameters.source_at_end_of_step)
      {
        const std::vector<MaterialState> &states = mechanics.states();
        const ConstitutiveModel          &model  = mechanics.constitutive_model();
        const typename HeatEquation<dim>::SourceModel D = [&](std::size_t k, double theta_q, double &d_theta) {
          const double power = model.plastic_power_at(states[k], theta_q, d_theta);
          d_theta *= chi;
          return chi * power;
        };
        return account(heat->solve_with_source_model(dt, D, theta));
      }
    const std::vector<double> D = heat_source_from_states(mechanics.states(), chi);
    return account(heat->solve(dt, D, theta));
  }

  template <int dim>
  ThermalReport
  StaggeredThermal<dim>::account(const ThermalReport &report)
  {
    if (report.converged)
      {
        heat_generated += report.heat_generated;
        heat_clipped += report.heat_clipped_at_melting + report.heat_removed_above_melting;
        heat_removed += report.heat_removed_above_melting;
      }
    return report;
  }

  template <int dim>
  void
  StaggeredThermal<dim>::remeshed(std::vector<double> temperature)
  {
    if (!heat)
      return;
    AssertThrow(temperature.size() == tria.n_vertices(),
                ExcMessage("StaggeredThermal::remeshed: " + std::to_string(temperature.size()) +
                           " temperatures for " + std::to_string(tria.n_vertices()) + " vertices"));
    theta = std::move(temperature);
    heat->setup(tria);
    mechanics.set_temperature(&theta, parameters.initial_temperature);
  }

  template <int dim>
  double
  StaggeredThermal<dim>::max_temperature() const
  {
    if (!heat || theta.empty())
      return isothermal_temperature;
    // Unused vertices (none after build_triangulation) would carry stale
    // values: take the maximum over vertices that have a DoF.
    double m = -1e300;
    const auto &vd = heat->vertex_dofs();
    for (std::size_t v = 0; v < theta.size(); ++v)
      if (vd[v] != numbers::invalid_dof_index)
        m = std::max(m, theta[v]);
    return m;
  }

  template <int dim>
  void
  StaggeredThermal<dim>::add_output(DataOut<dim> &data_out) const
  {
    if (!heat)
      return;
    heat->to_dof_vector(theta, output_vector);
    data_out.add_data_vector(heat->get_dof_handler(), output_vector, "temperature");
  }

  template class StaggeredThermal<2>;
  template class StaggeredThermal<3>;
} // namespace pfem_cut
