#include <pfem_cut/contact/chip_thickness.h>
#include <pfem_cut/output/scene_quantities.h>
#include <pfem_cut/output/summary_writer.h>
#include <pfem_cut/base/checked_output.h>
#include <pfem_cut/base/mpi_ranks.h>

#include <cmath>
#include <fstream>
#include <iomanip>

namespace pfem_cut
{
  template <int dim>
  SummaryWriter<dim>::SummaryWriter(const std::filesystem::path &file, const SummarySources<dim> &sources)
    : file(file)
    , in(sources)
  {}

  template <int dim>
  void
  SummaryWriter<dim>::write(const std::string &status, const RunTotals &totals, double time) const
  {
    // Into a temporary file renamed over the old one: a run killed while
    // writing leaves the previous summary, never half of one.
    const std::filesystem::path tmp = file.string() + ".tmp";
    {
      std::ofstream s(tmp);
      s << std::setprecision(12);
      s << "{\n  \"status\": \"" << status << "\",\n";
      write_validation(s);
      s << "  \"pressure_roughness\": " << pressure_roughness(in.tria, in.mechanics.vertex_pressure()) << ",\n";
      s << "  \"time_step_cut_backs\": " << totals.cut_backs << ",\n";
      write_remeshing(s);
      write_thermal(s);
      write_forces(s, time);
      write_phases(s);
      write_totals(s, totals);
      close_written(s, tmp);
    }
    std::filesystem::rename(tmp, file);
  }

  template <int dim>
  void
  SummaryWriter<dim>::write_validation(std::ostream &s) const
  {
    const ValidationParameters &validation = in.validation;
    if (validation.quantity == "none")
      return;
    const double v = validation_value(validation, in.tria, in.displacement, in.mechanics);
    s << "  \"quantity\": \"" << validation.quantity << "\",\n  \"value\": " << v << ",\n";
    if (validation.has_reference)
      s << "  \"reference\": " << validation.reference << ",\n  \"relative_error\": "
        << std::abs(v - validation.reference) / std::abs(validation.reference) << ",\n";
  }

  template <int dim>
  void
  SummaryWriter<dim>::write_remeshing(std::ostream &s) const
  {
    if (!in.pfem)
      return;
    const PfemStatistics &r = in.pfem->statistics();
    s << "  \"remeshes\": " << r.remeshes << ",\n  \"remeshes_undone\": " << r.remeshes_undone
      << ",\n  \"particles_inserted\": " << r.particles_inserted
      << ",\n  \"particles_inserted_preserving_material\": " << r.particles_inserted_preserving
      << ",\n  \"particles_removed\": " << r.particles_removed << ",\n  \"bodies_merged\": " << r.bodies_merged
      << ",\n  \"max_remesh_measure_change\": " << r.max_measure_change
      << ",\n  \"remesh_measure_change_sum\": " << r.measure_change_sum << ",\n  \"bodies\": " << in.pfem->n_bodies()
      << ",\n";
  }

  template <int dim>
  void
  SummaryWriter<dim>::write_thermal(std::ostream &s) const
  {
    if (!in.thermal.enabled())
      return;
    s << "  \"max_temperature\": " << in.thermal.max_temperature() << ",\n"
      << "  \"heat_linear_solves_iterative\": " << in.thermal.heat_equation()->iterative_solves << ",\n"
      << "  \"heat_linear_solves_direct\": " << in.thermal.heat_equation()->direct_solves << ",\n"
      << "  \"plastic_heat_generated\": " << in.thermal.plastic_heat_generated() << ",\n"
      << "  \"plastic_heat_clipped_at_melting\": " << in.thermal.plastic_heat_clipped_at_melting() << ",\n"
      << "  \"heat_removed_above_melting\": " << in.thermal.heat_removed_above_melting() << ",\n";
  }

  template <int dim>
  void
  SummaryWriter<dim>::write_forces(std::ostream &s, double time) const
  {
    if (!in.tool || !in.forces || in.forces->empty())
      return;
    // Steady state: mean and standard deviation over the last third of the
    // tool travel.
    for (const bool cutting : {true, false})
      {
        const SteadyForce f    = in.forces->steady(cutting);
        const char       *name = cutting ? "cutting_force" : "feed_force";
        s << "  \"steady_" << name << "_mean\": " << f.mean << ",\n  \"steady_" << name << "_std\": " << f.std
          << ",\n";
      }
    s << "  \"tool_travel\": " << in.forces->travel() << ",\n  \"max_penetration\": " << in.forces->max_penetration()
      << ",\n";
    // Deformed chip thickness on the final mesh (2D; null if there is no
    // chip above half an uncut thickness over the surface).
    const double t_c = chip_thickness(in.tria, *in.tool, time, in.surface_y);
    const double t_u = in.surface_y - in.tool->position(time)[1];
    if (std::isfinite(t_c))
      s << "  \"chip_thickness\": " << t_c << ",\n  \"uncut_chip_thickness\": " << t_u
        << ",\n  \"chip_compression_ratio\": " << t_c / t_u << ",\n";
    else
      s << "  \"chip_thickness\": null,\n  \"uncut_chip_thickness\": " << t_u << ",\n";
  }

  template <int dim>
  void
  SummaryWriter<dim>::write_phases(std::ostream &s) const
  {
    const std::array<double, 3> remesh = in.pfem ? in.pfem->statistics().seconds : std::array<double, 3>{};
    const auto                  phases = in.timer.get_summary_data(TimerOutput::total_wall_time);
    s << "  \"phase_seconds\": {";
    for (const auto &[name, seconds] : phases)
      s << "\"" << name << "\": " << seconds << ", ";
    s << "\"assembly\": " << in.mechanics.assembly_seconds << ", \"linear solve\": " << in.mechanics.solve_seconds
      << ", \"contact\": " << in.mechanics.contact_seconds << ", \"Delaunay\": " << remesh[0]
      << ", \"alpha-shape and quality\": " << remesh[1] << ", \"refinement and bodies\": " << remesh[2] << "},\n";
  }

  template <int dim>
  void
  SummaryWriter<dim>::write_totals(std::ostream &s, const RunTotals &totals) const
  {
    const LuReuseSolver::Statistics          &lu  = in.mechanics.linear_solve_statistics();
    const BlockSaddlePointSolver::Statistics &amg = in.mechanics.block_solve_statistics();
    s << "  \"steps\": " << totals.steps << ",\n  \"newton_iterations_total\": " << totals.newton_iterations
      << ",\n  \"line_search_cuts_total\": " << totals.line_search_cuts
      << ",\n  \"residual_only_assemblies_repeated\": " << totals.extra_assemblies
      << ",\n  \"predictor_resets\": " << totals.predictor_resets
      << ",\n  \"layout_predictions_used\": " << in.mechanics.layout_predictions_used
      << ",\n  \"layout_predictions_failed\": " << in.mechanics.layout_predictions_failed
      << ",\n  \"linear_factorizations\": " << lu.factorizations
      << ",\n  \"linear_solves_on_kept_factors\": " << lu.reused_solves
      << ",\n  \"gmres_iterations_on_kept_factors\": " << lu.gmres_iterations
      << ",\n  \"kept_factors_rejected\": " << lu.rejected_reuses
      << ",\n  \"amg_solves\": " << amg.solves << ",\n  \"amg_gmres_iterations\": " << amg.iterations
      << ",\n  \"amg_setups\": " << amg.setups << ",\n  \"amg_solves_on_kept_hierarchies\": " << amg.reused_solves
      << ",\n  \"amg_kept_hierarchies_rejected\": " << amg.rejected_reuses
      << ",\n  \"amg_fallbacks_to_factorization\": " << in.mechanics.block_solve_fallbacks()
      << ",\n  \"amg_setup_seconds\": " << amg.setup_seconds
      << ",\n  \"amg_gmres_seconds\": " << amg.iteration_seconds
      << ",\n  \"mpi_ranks\": " << n_ranks()
      << ",\n  \"wall_seconds\": " << totals.wall_seconds << ",\n  \"n_nodes\": " << in.tria.n_vertices()
      << ",\n  \"n_cells\": " << in.tria.n_active_cells() << ",\n  \"n_dofs\": " << in.mechanics.n_dofs()
      << "\n}\n";
  }

  template class SummaryWriter<2>;
  template class SummaryWriter<3>;
} // namespace pfem_cut
