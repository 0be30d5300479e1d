// Adiabatic homogeneous compression at constant strain rate, staggered as in
// Section 2.3: MixedMechanics<dim> (J2 + Johnson–Cook, Table 4) at the
// temperature of the last step, commit (mesh → x_{n+1}), then
// HeatEquation<dim> with D = χ σ_y ξ̇ (Eq. 5) from the committed states.
//
// The block is compressed in y with rollers on x = 0 and y = 0 (2D: plane
// strain; 3D: also z = 0), every face adiabatic. The deformation is affine,
// so every quadrature point has the same state and the temperature stays
// uniform; the heat equation then reduces to ρc Δθ = χ σ_y Δξ per step.
// Checked, relative 1e-6 (of the rise):
//   θ − θ0 = χ Σ_steps σ_y,n+1 Δξ_{n+1} / ρc   (the rectangle rule of the code,
//            accumulated independently from the committed states),
// in the elastic range (ξ = 0: no rise at all, |Δθ| ≤ 1e-12 K) and in the
// plastic range; plus: the J-weighted (reference-volume) variant gives the
// same rise, thermal softening lowers σ_y by the JC factor, each heat solve
// takes one Newton iteration, and the mechanical Newton stays quadratic.
// Part 2 drives the same problem through StaggeredThermal<2> (the time-loop
// wrapper): off → no DoFs and the isothermal temperature; on → the same rise;
// a remesh (triangulation rebuilt from the moved vertices) keeps θ and the
// coupling; add_output() writes a "temperature" field.
#include <deal.II/base/mpi.h>

#include <pfem_cut/constitutive/hardening_law.h>
#include <pfem_cut/constitutive/j2_plasticity.h>
#include <pfem_cut/geometry/initial_geometry.h>
#include <pfem_cut/geometry/simplex_mesh.h>
#include <pfem_cut/mechanics/mixed_mechanics.h>
#include <pfem_cut/thermal/heat_equation.h>
#include <pfem_cut/thermal/staggered_thermal.h>

#include <deal.II/numerics/data_out.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <numeric>
#include <sstream>

using namespace pfem_cut;

namespace
{
  int failures = 0;

  void
  check(bool ok, const std::string &what, double value, double reference, double tol)
  {
    std::printf("%-62s value % .9e  ref % .9e  tol %.1e  %s\n", what.c_str(), value, reference, tol,
                ok ? "ok" : "FAIL");
    if (!ok)
      ++failures;
  }

  template <int dim>
  void
  run()
  {
    std::printf("== %uD adiabatic compression, strain rate 1e3/s, Johnson-Cook (Table 4)\n", dim);
    const double edge = 1e-3, strain_rate = 1e3, theta0 = 293.15;
    const JohnsonCookHardening::Constants jc{860e6, 683e6, 0.47, 0.035, 1.0, 1.0, theta0, 1793.0};
    ElasticConstants                      e;
    e.E  = 210e9;
    e.nu = 0.3;
    const J2Plasticity model(e, std::make_unique<JohnsonCookHardening>(jc));
    SolverParameters   sp;
    sp.residual_tolerance = sp.increment_tolerance = 1e-10;

    const GeometryParameters g = GeometryParameters::box(std::vector<double>(dim, 0.0), std::vector<double>(dim, edge),
                                                         std::vector<unsigned int>(dim, dim == 2 ? 4 : 2));
    Triangulation<dim> tria;
    build_triangulation(make_initial_mesh<dim>(g), tria);

    MechanicalBoundaryConditions<dim> bc;
    for (unsigned int d = 0; d < dim; ++d)
      {
        std::array<bool, dim> mask{};
        mask[d]           = true;
        bc.fixed[2 * d]   = mask; // roller on the lower face of axis d
      }
    std::array<bool, dim> ymask{};
    ymask[1] = true;
    Tensor<1, dim> v;
    v[1]           = -strain_rate * edge; // initial strain rate 1e3/s
    bc.velocity[3] = {ymask, v};

    MixedMechanics<dim> mech(model, sp);
    mech.setup(tria);
    ThermalParameters tp; // Table 4: ρc = 3.5155e6, k = 14, χ = 0.9; adiabatic
    HeatEquation<dim> heat(tp), heat_J(tp);
    heat.setup(tria);
    heat_J.setup(tria);
    std::vector<double> T(tria.n_vertices(), theta0), T_J = T;
    mech.set_temperature(&T, 0.0); // the staggered coupling: θ_n feeds step n+1

    const unsigned int nq = mech.n_q_points();
    const std::size_t  n_qp = tria.n_active_cells() * nq;
    std::vector<double> expected_rise(n_qp, 0.0), xi_old(n_qp, 0.0);
    double              t = 0, max_mech_c = 0, worst_elastic = 0;
    unsigned int        max_heat_its = 0, max_mech_its = 0;
    bool                elastic_checked = false, ok_all = true;
    // Δt = 1e-6 s (Δε = 1e-3): three elastic steps first; then 1e-5 s.
    for (unsigned int step = 0; step < 33; ++step)
      {
        const double       dt = step < 3 ? 1e-6 : 1e-5;
        const NewtonReport mr = mech.solve_step(t, dt, bc);
        if (!mr.converged)
          {
            std::printf("mechanical step %u failed: %s\n", step, mr.failure.c_str());
            ++failures;
            return;
          }
        max_mech_its = std::max(max_mech_its, mr.iterations);
        std::printf("   mechanics Newton residuals:");
        for (const double r : mr.residuals)
          std::printf(" %.1e", r);
        std::printf("\n");
        // Quadratic: r_{k+1} / r_k² bounded once r_k < 1e-1.
        for (std::size_t i = 1; i + 1 < mr.residuals.size(); ++i)
          if (mr.residuals[i] < 1e-1 && mr.residuals[i + 1] > 1e-12) // above round-off
            max_mech_c = std::max(max_mech_c, mr.residuals[i + 1] / (mr.residuals[i] * mr.residuals[i]));
        mech.commit();
        t += dt;

        // Heat on the mesh at x_{n+1} (commit moved it).
        const std::vector<MaterialState> &states = mech.states();
        const std::vector<double>         D      = heat_source_from_states(states, tp.taylor_quinney);
        std::vector<double>               J(n_qp);
        for (std::size_t k = 0; k < n_qp; ++k)
          J[k] = states[k].J;
        const double        theta_seen = T[0]; // what the mechanics used (uniform)
        const ThermalReport hr         = heat.solve(dt, D, T);
        const ThermalReport hj = heat_J.solve(dt, D, T_J, &J);
        if (!hr.converged || !hj.converged)
          {
            std::printf("heat step %u failed: %s %s\n", step, hr.failure.c_str(), hj.failure.c_str());
            ++failures;
            return;
          }
        max_heat_its = std::max({max_heat_its, hr.iterations, hj.iterations});

        // Independent account: χ σ_y Δξ / ρc per point.
        double xi = 0, sy = 0;
        for (std::size_t k = 0; k < n_qp; ++k)
          {
            expected_rise[k] += tp.taylor_quinney * states[k].yield_stress * (states[k].xi - xi_old[k]) / tp.heat_capacity;
            xi_old[k] = states[k].xi;
            xi += states[k].xi / n_qp;
            sy += states[k].yield_stress / n_qp;
          }
        const double mean_rise = std::accumulate(expected_rise.begin(), expected_rise.end(), 0.0) / n_qp;
        double       spread = 0, err = 0, err_J = 0;
        for (std::size_t k = 0; k < n_qp; ++k)
          spread = std::max(spread, std::abs(expected_rise[k] - mean_rise));
        for (std::size_t vtx = 0; vtx < T.size(); ++vtx)
          {
            err   = std::max(err, std::abs((T[vtx] - theta0) - mean_rise));
            err_J = std::max(err_J, std::abs(T_J[vtx] - T[vtx]));
          }
        const bool elastic = xi == 0.0;
        std::printf("   step %2u t=%.3e  xi=%.5f  sigma_y=%.5e  dT=%.6e K  |err|=%.2e  spread=%.1e  "
                    "Newton mech %u heat %u (heat r: %.1e -> %.1e)\n",
                    step, t, xi, sy, mean_rise, err, spread, mr.iterations, hr.iterations, hr.residuals.front(),
                    hr.residuals.back());
        if (elastic)
          {
            elastic_checked = true;
            worst_elastic   = std::max(worst_elastic, err);
            for (const double Tv : T)
              worst_elastic = std::max(worst_elastic, std::abs(Tv - theta0));
          }
        else
          {
            // 1e-12 K: θ ≈ 300 K is stored to ~6e-14 K, so a rise below that
            // (the yield onset step) cannot show in θ at all.
            const bool ok = err <= 1e-6 * mean_rise + 1e-12 && err_J <= 1e-6 * mean_rise + 1e-12;
            ok_all        = ok_all && ok;
          }
        if (step == 32)
          {
            check(err <= 1e-6 * mean_rise, "final rise vs chi*sum(sigma_y dxi)/rho_c, |err|/rise", err / mean_rise, 0, 1e-6);
            check(err_J <= 1e-6 * mean_rise, "J-weighted variant: |T_J - T| / rise", err_J / mean_rise, 0, 1e-6);
            check(mean_rise > 50, "plastic heating is substantial (rise in K)", mean_rise, 50, 0);
            // Thermal softening at the point: σ_y equals the JC formula at
            // the temperature the mechanics saw (θ_n, staggered).
            const MaterialState &s     = states[0];
            const double         rate  = s.xi_rate > 1.0 ? 1.0 + jc.C * std::log(s.xi_rate) : 1.0;
            const double         soft  = 1.0 - (theta_seen - jc.T0) / (jc.Tmelt - jc.T0);
            const double         sy_jc = (jc.A + jc.B * std::pow(s.xi, jc.n)) * rate * soft;
            check(std::abs(s.yield_stress - sy_jc) <= 1e-10 * sy_jc,
                  "sigma_y of the coupled step = JC(xi, xi_rate, theta_n), rel", std::abs(s.yield_stress / sy_jc - 1), 0,
                  1e-10);
            std::printf("   softening factor at theta_n = %.3f K: %.6f, rate factor %.6f\n", theta_seen, soft, rate);
          }
      }
    check(elastic_checked && worst_elastic <= 1e-12, "elastic range: no temperature change [K]", worst_elastic, 0, 1e-12);
    check(ok_all, "plastic range: every step within 1e-6 of the rise (+1e-12 K)", ok_all, 1, 0);
    check(max_heat_its == 1, "heat Newton iterations per step (constant data)", max_heat_its, 1, 0);
    check(max_mech_c < 10, "mechanics Newton quadratic: max r_{k+1}/r_k^2", max_mech_c, 10, 0);
    std::printf("   max mechanical Newton iterations: %u\n", max_mech_its);
  }

  void
  staggered_driver()
  {
    std::printf("== StaggeredThermal<2>: switch, rise, remesh, output\n");
    const double edge = 1e-3, theta0 = 293.15;
    const JohnsonCookHardening::Constants jc{860e6, 683e6, 0.47, 0.035, 1.0, 1.0, theta0, 1793.0};
    const J2Plasticity model(ElasticConstants{}, std::make_unique<JohnsonCookHardening>(jc));
    SolverParameters   sp;
    const SimplexMesh<2> initial_mesh = make_initial_mesh<2>(GeometryParameters::box({0, 0}, {edge, edge}, {3, 3}));
    MechanicalBoundaryConditions<2> bc;
    bc.fixed[0]    = {{true, false}};
    bc.fixed[2]    = {{false, true}};
    bc.velocity[3] = {std::array<bool, 2>{{false, true}}, Tensor<1, 2>({0.0, -1.0})};

    // off; on with σ_y at θ_n in the heat source ("start of step"); on with
    // σ_y at θ_{n+1} ("end of step", the default).
    for (const int variant : {0, 1, 2})
      {
        const bool on = variant > 0;
        SimplexMesh<2> mesh = initial_mesh; // each variant from the undeformed block
        Triangulation<2> tria;
        build_triangulation(mesh, tria);
        MixedMechanics<2> mech(model, sp);
        mech.setup(tria);
        ThermalParameters tp;
        tp.enabled               = on;
        tp.source_at_end_of_step = variant == 2;
        StaggeredThermal<2> thermal(tp, mech, tria, 500.0);
        const std::string   tag = variant == 1 ? "on, start of step" : "on, end of step";
        double       rise = 0, t = 0;
        bool         ok   = true;
        std::vector<double> xi_old(tria.n_active_cells() * mech.n_q_points(), 0.0);
        for (unsigned int step = 0; step < 12; ++step)
          {
            if (step == 6 && on)
              {
                // A "remesh": same connectivity at the moved positions; the
                // states restart (setup), the temperature is carried over.
                for (unsigned int v = 0; v < mesh.vertices.size(); ++v)
                  mesh.vertices[v] = tria.get_vertices()[v];
                std::vector<double> carried = thermal.vertex_temperature();
                build_triangulation(mesh, tria);
                mech.setup(tria);
                thermal.remeshed(carried);
                std::fill(xi_old.begin(), xi_old.end(), 0.0);
              }
            const NewtonReport mr = mech.solve_step(t, 1e-5, bc);
            ok = ok && mr.converged;
            mech.commit();
            t += 1e-5;
            const ThermalReport hr = thermal.step(1e-5);
            ok = ok && hr.converged && hr.iterations <= (variant == 2 ? 2u : variant == 1 ? 1u : 0u);
            const auto  &s       = mech.states();
            const double theta_n = theta0 + rise; // uniform: what the mechanics used
            double       r       = 0;
            for (std::size_t k = 0; k < s.size(); ++k)
              {
                // a = χ σ_y(θ_n) Δξ / ρc; with σ_y at θ_{n+1} = σ_y(θ_n) s(θ)/s(θ_n),
                // s = 1 − (θ − T0)/(Tm − T0) (m = 1): ρc r = χΔξσ_y(θ_n)(1 − r/((Tm−T0)s_n)).
                const double a   = tp.taylor_quinney * s[k].yield_stress * (s[k].xi - xi_old[k]) / tp.heat_capacity;
                const double s_n = 1.0 - (theta_n - jc.T0) / (jc.Tmelt - jc.T0);
                r += (variant == 2 ? a / (1.0 + a / ((jc.Tmelt - jc.T0) * s_n)) : a) / s.size();
                xi_old[k] = s[k].xi;
              }
            rise += r;
          }
        if (!on)
          {
            check(ok && !thermal.enabled() && thermal.vertex_temperature().empty() &&
                    thermal.heat_equation() == nullptr,
                  "off: no temperature DoFs/vector, steps converge trivially", ok, 1, 0);
            check(thermal.max_temperature() == 500.0, "off: max temperature = isothermal temperature",
                  thermal.max_temperature(), 500.0, 0);
            continue;
          }
        const double Tmax = thermal.max_temperature();
        check(ok && std::abs(Tmax - theta0 - rise) <= 1e-6 * rise,
              tag + ", remesh at step 6: max T - T0 vs chi*sum(sigma_y dxi)/rho_c", Tmax - theta0, rise,
              1e-6 * rise);
        if (variant == 1)
          continue;
        DataOut<2> data_out;
        data_out.attach_dof_handler(mech.get_dof_handler());
        thermal.add_output(data_out);
        data_out.build_patches(mech.get_mapping(), 1);
        std::ostringstream vtu;
        data_out.write_vtu(vtu);
        check(vtu.str().find("temperature") != std::string::npos, "on: VTU output has a 'temperature' field",
              vtu.str().size(), 0, 0);
      }
  }

  // One heat step of a point just below T_melt with a large plastic strain
  // increment (ξ̇ = 1e6 1/s for 1e-5 s): with σ_y at θ_n the explicit source
  // heats it past T_melt, with σ_y at θ_{n+1} it stays below and equals the
  // closed form r = a / (1 + a / ((Tm − T0) s_n)) of Johnson–Cook with m = 1.
  void
  melting_bound()
  {
    std::printf("== heat source at the start vs the end of the step, near T_melt\n");
    const double theta0 = 293.15, theta_n = 1700.0, dt = 1e-5;
    const JohnsonCookHardening::Constants jc{860e6, 683e6, 0.47, 0.035, 1.0, 1.0, theta0, 1793.0};
    const J2Plasticity model(ElasticConstants{}, std::make_unique<JohnsonCookHardening>(jc));
    Triangulation<2> tria;
    build_triangulation(make_initial_mesh<2>(GeometryParameters::box({0, 0}, {1e-3, 1e-3}, {3, 3})), tria);
    for (const bool lumped : {false, true})
      {
        ThermalParameters tp;
        tp.enabled         = true;
        tp.lumped_capacity = lumped; // lumped: the source's θ is each row's nodal θ_i
        const std::string tag = lumped ? " (lumped)" : " (consistent)";
        HeatEquation<2>   heat(tp);
        heat.setup(tria);
        MaterialState s;
        s.xi           = 1.0;
        s.xi_rate      = 1e6;
        s.yield_stress = JohnsonCookHardening(jc).flow_stress(s.xi, s.xi_rate, theta_n).value;
        const std::vector<MaterialState> states(tria.n_active_cells() * heat.n_q_points(), s);

        std::vector<double> T_explicit(tria.n_vertices(), theta_n), T_implicit = T_explicit;
        const std::vector<double> D = heat_source_from_states(states, tp.taylor_quinney);
        const ThermalReport       re = heat.solve(dt, D, T_explicit);
        const HeatEquation<2>::SourceModel source = [&](std::size_t k, double theta, double &d_theta) {
          const double power = model.plastic_power_at(states[k], theta, d_theta);
          d_theta *= tp.taylor_quinney;
          return tp.taylor_quinney * power;
        };
        const ThermalReport ri  = heat.solve_with_source_model(dt, source, T_implicit);
        const double        a   = tp.taylor_quinney * s.yield_stress * s.xi_rate * dt / tp.heat_capacity;
        const double        s_n = 1.0 - (theta_n - jc.T0) / (jc.Tmelt - jc.T0);
        const double        r   = a / (1.0 + a / ((jc.Tmelt - jc.T0) * s_n));
        const double        Te  = *std::max_element(T_explicit.begin(), T_explicit.end());
        const double        Ti  = *std::max_element(T_implicit.begin(), T_implicit.end());
        check(re.converged && Te > jc.Tmelt, "start of step: one step heats past T_melt (K)" + tag, Te, jc.Tmelt, 0);
        check(ri.converged && Ti < jc.Tmelt, "end of step: the same step stays below T_melt (K)" + tag, Ti, jc.Tmelt, 0);
        check(ri.converged && std::abs(Ti - theta_n - r) <= 1e-8 * r, "end of step: rise = a/(1 + a/((Tm-T0) s_n)) (K)" + tag,
              Ti - theta_n, r, 1e-8 * r);
        check(ri.iterations <= 2, "end of step: Newton iterations (D linear in theta for m = 1)" + tag, ri.iterations, 2, 0);
      }
  }
} // namespace

int
main(int argc, char **argv)
{
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  run<2>();
  run<3>();
  staggered_driver();
  melting_bound();
  std::printf("%s: %d failure(s)\n", failures ? "FAILED" : "PASSED", failures);
  return failures ? 1 : 0;
}
