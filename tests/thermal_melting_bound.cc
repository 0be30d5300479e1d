// The heat equation's bound at the melting temperature
// (HeatEquation::set_melting_temperature, doc/thermal.md "Bound at the
// melting temperature"), with the explicit heat source D = χ σ_y ξ̇ of Eq. 5
// at θ_n (Thermal/Heat source temperature = start of step, the default):
//  1. one material point (J2 + Johnson–Cook, Table 4) at ξ = 100 stretched
//     by a huge increment (ln λ = 4 in 1 µs; Simo's return gives Δξ ≈ 1) at
//     θ_n = 1700 K: its adiabatic rise χσ_yΔξ/ρc passes T_melt = 1793 K. For
//     m = 1 that happens at any θ_n once χ(A + Bξⁿ)(1 + C ln(ξ̇/ξ̇_ref))Δξ >
//     ρc(T_melt − T0), i.e. (A + Bξⁿ)·rate·Δξ > 5.8 GPa; the same point at
//     θ = T_melt returns to s = 0
//     with a finite tangent (σ_y = 0: the return mapping stays well posed);
//  2. that state in every cell of a 3x3 box, one heat step, lumped and
//     consistent capacity: θ ≤ T_melt everywhere, every node at T_melt, and
//     stored heat + clipped heat = χ∫σ_y ξ̇ dV Δt, the plastic heat computed
//     here from the state (relative 1e-12);
//  3. the state in one cell only (a hot spot next to cold material, with
//     conduction): θ ≤ T_melt and the same energy balance; on this mesh
//     (right triangles, the P1 stiffness has no positive off-diagonal) the
//     lumped step needs no post-solve guard (discrete maximum principle);
//     the consistent one may, and its share is booked;
//  4. far below T_melt nothing is clipped (the result equals the unbounded
//     solve bit for bit), and the 'end of step' source (θ-dependent, not
//     clipped) still ends below T_melt;
//  5. melting_temperature(model) is Johnson–Cook's Tmelt for J2 + JC and
//     +∞ for a model without one.
#include <deal.II/base/mpi.h>
#include <deal.II/base/quadrature_lib.h>

#include <pfem_cut/constitutive/j2_plasticity.h>
#include <pfem_cut/geometry/initial_geometry.h>
#include <pfem_cut/geometry/simplex_mesh.h>
#include <pfem_cut/thermal/heat_equation.h>
#include <pfem_cut/thermal/melting_temperature.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <string>

#include "test_checks.h"

using namespace pfem_cut;
using test_checks::check;

namespace
{
  const JohnsonCookHardening::Constants jc{860e6, 683e6, 0.47, 0.035, 1.0, 1.0, 293.15, 1793.0};
  const double                          dt = 1e-6;

  /// Isochoric stretch f = diag(λ^-½, λ, λ^-½), ln λ = log_stretch, of a
  /// point at ξ = 100 (the edge's stagnation zone), temperature θ.
  MaterialState
  stretched_point(const J2Plasticity &model, double theta, double log_stretch, StressResponse &response)
  {
    MaterialState committed;
    committed.xi = 100.0;
    StrainIncrement inc;
    inc.dt          = dt;
    inc.temperature = theta;
    inc.f           = Tensor<2, 3>();
    inc.f[0][0]     = std::exp(-0.5 * log_stretch);
    inc.f[1][1]     = std::exp(log_stretch);
    inc.f[2][2]     = std::exp(-0.5 * log_stretch);
    MaterialState trial;
    model.update(inc, committed, trial, response);
    return trial;
  }

  double
  max_of(const std::vector<double> &v)
  {
    return *std::max_element(v.begin(), v.end());
  }

  /// One explicit heat step of `states` from θ_n on `tria`, bounded at
  /// Tmelt; checks θ ≤ Tmelt and stored + clipped + removed = generated.
  /// Returns the report.
  ThermalReport
  bounded_step(const Triangulation<2> &tria, bool lumped, const std::vector<MaterialState> &states,
               double theta_start, double expected_generated, const std::string &tag, std::vector<double> &T)
  {
    ThermalParameters tp;
    tp.enabled         = true;
    tp.lumped_capacity = lumped;
    HeatEquation<2> heat(tp);
    heat.setup(tria);
    heat.set_melting_temperature(jc.Tmelt);
    T.assign(tria.n_vertices(), theta_start);
    const double        before = heat.heat_content(T);
    const ThermalReport r      = heat.solve(dt, heat_source_from_states(states, tp.taylor_quinney), T);
    const double        stored = heat.heat_content(T) - before;
    check(r.converged, tag + ": converged", r.converged, 1, 0);
    check(max_of(T) <= jc.Tmelt, tag + ": max T <= T_melt (K)", max_of(T), jc.Tmelt, 0);
    check(std::abs(r.heat_generated - expected_generated) <= 1e-12 * expected_generated,
          tag + ": heat generated = chi * sum sigma_y xi_dot dV dt (J/m)", r.heat_generated, expected_generated,
          1e-12 * expected_generated);
    const double booked = stored + r.heat_clipped_at_melting + r.heat_removed_above_melting;
    check(std::abs(booked - r.heat_generated) <= 1e-12 * r.heat_generated,
          tag + ": stored + clipped + removed = generated (J/m)", booked, r.heat_generated,
          1e-12 * r.heat_generated);
    std::printf("  %s: clipped %.6e J/m, guard %.6e J/m (%u nodes), stored %.6e J/m\n", tag.c_str(),
                r.heat_clipped_at_melting, r.heat_removed_above_melting, r.nodes_lowered_to_melting, stored);
    return r;
  }
  const double chi = 0.9, theta_n = 1700.0;

  /// 1. The point: the unbounded rise passes T_melt; at T_melt s = 0.
  MaterialState
  check_point(const J2Plasticity &model)
  {
    StressResponse      response;
    const MaterialState hot  = stretched_point(model, theta_n, 4.0, response);
    const double        rise = chi * hot.plastic_power() * dt / ThermalParameters().heat_capacity;
    check(hot.xi_rate > 0 && theta_n + rise > jc.Tmelt + 20, "point: unbounded adiabatic rise passes T_melt (K)",
          theta_n + rise, jc.Tmelt, 0);
    StressResponse      melted_response;
    const MaterialState melted = stretched_point(model, jc.Tmelt, 4.0, melted_response);
    bool                finite = true;
    for (unsigned int i = 0; i < 3; ++i)
      for (unsigned int j = 0; j < 3; ++j)
        for (unsigned int k = 0; k < 3; ++k)
          for (unsigned int l = 0; l < 3; ++l)
            finite = finite && std::isfinite(melted_response.c_dev[i][j][k][l]);
    const double s_tol = 1e-12 * model.shear_modulus();
    check(melted.yield_stress == 0 && melted_response.tau_dev.norm() <= s_tol && finite,
          "point at T_melt: sigma_y = 0, |s| = 0 (Pa), finite tangent", melted_response.tau_dev.norm(), 0, s_tol);
    check(melted.plastic_power() == 0, "point at T_melt: no plastic heat (W/m^3)", melted.plastic_power(), 0, 0);
    return hot;
  }

  /// 3. The state in the cells around the interior vertex at (1/3, 1/3) mm.
  void
  check_hot_spot(const Triangulation<2> &tria, const MaterialState &hot, unsigned int n_q, double side)
  {
    std::vector<MaterialState> spot(tria.n_active_cells() * n_q, MaterialState());
    double                     hot_area = 0;
    for (const auto &cell : tria.active_cell_iterators())
      for (const unsigned int v : cell->vertex_indices())
        if (cell->vertex(v).distance(Point<2>(side / 3, side / 3)) < 1e-3 * side)
          {
            for (unsigned int q = 0; q < n_q; ++q)
              spot[cell->active_cell_index() * n_q + q] = hot;
            hot_area += cell->measure();
          }
    const double        generated = chi * hot.plastic_power() * hot_area * dt;
    std::vector<double> T;
    for (const bool lumped : {true, false})
      {
        const std::string   tag = std::string("hot spot, ") + (lumped ? "lumped" : "consistent");
        const ThermalReport r   = bounded_step(tria, lumped, spot, theta_n, generated, tag, T);
        check(r.heat_clipped_at_melting > 0, tag + ": some heat is clipped (J/m)", r.heat_clipped_at_melting, 0, 0);
        if (lumped)
          check(r.heat_removed_above_melting == 0, tag + ": maximum principle, no guard needed (J/m)",
                r.heat_removed_above_melting, 0, 0);
      }
  }

  /// 4. Far below T_melt the bound changes nothing; the end-of-step source
  /// stays below T_melt by itself.
  void
  check_unclipped(const Triangulation<2> &tria, const J2Plasticity &model, const std::vector<MaterialState> &hot,
                  unsigned int n_q)
  {
    StressResponse                   r0;
    const MaterialState              mild = stretched_point(model, 293.15, 5e-3, r0);
    const std::vector<MaterialState> states(tria.n_active_cells() * n_q, mild);
    ThermalParameters                tp;
    tp.enabled = true;
    HeatEquation<2> bounded(tp), unbounded(tp);
    bounded.setup(tria);
    unbounded.setup(tria);
    bounded.set_melting_temperature(jc.Tmelt);
    std::vector<double> Tb(tria.n_vertices(), 293.15), Tu = Tb;
    const std::vector<double> D  = heat_source_from_states(states, chi);
    const ThermalReport       rb = bounded.solve(dt, D, Tb);
    unbounded.solve(dt, D, Tu);
    check(Tb == Tu && rb.heat_clipped_at_melting == 0 && rb.heat_removed_above_melting == 0,
          "far below T_melt: bounded = unbounded, bit for bit (K)", max_of(Tb), max_of(Tu), 0);

    tp.lumped_capacity = true;
    HeatEquation<2> implicit(tp);
    implicit.setup(tria);
    implicit.set_melting_temperature(jc.Tmelt);
    const HeatEquation<2>::SourceModel source = [&](std::size_t k, double theta, double &d_theta) {
      const double power = model.plastic_power_at(hot[k], theta, d_theta);
      d_theta *= chi;
      return chi * power;
    };
    std::vector<double> Ti(tria.n_vertices(), theta_n);
    const ThermalReport ri = implicit.solve_with_source_model(dt, source, Ti);
    check(ri.converged && max_of(Ti) < jc.Tmelt && ri.heat_removed_above_melting == 0,
          "end of step, lumped: below T_melt by itself, no guard (K)", max_of(Ti), jc.Tmelt, 0);
  }
} // namespace

int
main(int argc, char **argv)
{
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  const J2Plasticity  model(ElasticConstants{}, std::make_unique<JohnsonCookHardening>(jc));
  const MaterialState hot = check_point(model);

  Triangulation<2> tria;
  const double     side = 1e-3;
  build_triangulation(make_initial_mesh<2>(GeometryParameters::box({0, 0}, {side, side}, {3, 3})), tria);
  const unsigned int n_q = QGaussSimplex<2>(2).size(); // the rule of HeatEquation and MixedMechanics

  // 2. The state everywhere.
  const std::vector<MaterialState> everywhere(tria.n_active_cells() * n_q, hot);
  std::vector<double>              T;
  for (const bool lumped : {true, false})
    {
      const std::string tag = std::string("uniform, ") + (lumped ? "lumped" : "consistent");
      bounded_step(tria, lumped, everywhere, theta_n, chi * hot.plastic_power() * side * side * dt, tag, T);
      const double lowest = *std::min_element(T.begin(), T.end());
      check(std::abs(lowest - jc.Tmelt) <= 1e-9 * jc.Tmelt, tag + ": every node at T_melt (K)", lowest, jc.Tmelt,
            1e-9 * jc.Tmelt);
    }
  check_hot_spot(tria, hot, n_q, side);
  check_unclipped(tria, model, everywhere, n_q);

  // 5. Where the bound comes from.
  check(melting_temperature(model) == jc.Tmelt, "melting_temperature(J2 + Johnson-Cook) = Tmelt (K)",
        melting_temperature(model), jc.Tmelt, 0);
  const J2Plasticity linear(ElasticConstants{}, std::make_unique<LinearHardening>(400e6, 1e9));
  check(std::isinf(melting_temperature(linear)), "melting_temperature(J2 + linear hardening) = inf",
        melting_temperature(linear), std::numeric_limits<double>::infinity(), 0);
  return test_checks::finish();
}
