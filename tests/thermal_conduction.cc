// Heat conduction by HeatEquation<dim> (Eq. 1, third line; backward Euler,
// Section 2.3), no mechanics:
//  A. 2D semi-infinite body (a long one-cell-thick strip) with a step of the
//     temperature at x = 0 at t = 0, against θ = θ0 + (θs−θ0) erfc(x/(2√(κt))).
//     Mesh and time step are refined together with Δt ∝ h², so that the
//     O(h²) error of P1 and the O(Δt) error of backward Euler both fall by
//     4 per level: the observed L2 rate in h must be 2 (asserted 2 ± 0.2 on
//     the finest pairs). The far end is adiabatic, its erfc value < 1e-12.
//  B. The same in a short 3D bar (tetrahedra), three levels, rate 2 ± 0.25.
//  C. Prescribed flux in at x = 0, convection out at x = L: the steady
//     profile is linear, hence exact in P1; and in every transient step the
//     change of heat content equals generated minus lost heat (discrete
//     energy balance of backward Euler, consistent and lumped capacity).
//  A and C also run with "Lumped capacity" (row-sum lumping): same rate 2.
//  A2. Δt alone halved on a fine mesh: backward-Euler rate 1 (± 0.15).
//  C also in 3D (triangular boundary faces).
//  D. θ-dependent conductivity k = k0(1 + β(θ − θr)) (ThermalMaterial):
//     Newton converges quadratically, and the steady solution matches the
//     Kirchhoff-transform solution.
#include <deal.II/base/mpi.h>
#include <deal.II/base/quadrature_lib.h>
#include <deal.II/fe/fe_values.h>

#include <pfem_cut/geometry/initial_geometry.h>
#include <pfem_cut/geometry/simplex_mesh.h>
#include <pfem_cut/thermal/heat_equation.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <vector>

using namespace pfem_cut;

namespace
{
  int failures = 0;

  void
  check(bool ok, const std::string &what, double value, double reference, double tol)
  {
    std::printf("%-60s value % .6e  ref % .6e  tol %.1e  %s\n", what.c_str(), value, reference, tol,
                ok ? "ok" : "FAIL");
    if (!ok)
      ++failures;
  }

  template <int dim>
  void
  make_bar(Triangulation<dim> &tria, double L, double H, unsigned int nx)
  {
    std::vector<double>       upper(dim, H);
    std::vector<unsigned int> cells(dim, 1);
    upper[0] = L;
    cells[0] = nx;
    const GeometryParameters g = GeometryParameters::box(std::vector<double>(dim, 0.0), upper, cells);
    const SimplexMesh<dim> mesh = make_initial_mesh<dim>(g);
    build_triangulation(mesh, tria);
  }

  /// ‖θ_h − θ_exact‖_L2 with a degree-4 rule.
  template <int dim>
  double
  l2_error(const HeatEquation<dim> &heat, const std::vector<double> &T, const std::function<double(double)> &exact)
  {
    dealii::Vector<double> u;
    heat.to_dof_vector(T, u);
    const QGaussSimplex<dim>             q(4);
    FEValues<dim>                        fev(heat.get_mapping(), heat.get_dof_handler().get_fe(), q,
                      update_values | update_quadrature_points | update_JxW_values);
    std::vector<types::global_dof_index> dofs(heat.get_dof_handler().get_fe().n_dofs_per_cell());
    double                               e2 = 0;
    for (const auto &cell : heat.get_dof_handler().active_cell_iterators())
      {
        fev.reinit(cell);
        cell->get_dof_indices(dofs);
        for (unsigned int k = 0; k < q.size(); ++k)
          {
            double uh = 0;
            for (unsigned int i = 0; i < dofs.size(); ++i)
              uh += fev.shape_value(i, k) * u(dofs[i]);
            const double d = uh - exact(fev.quadrature_point(k)[0]);
            e2 += d * d * fev.JxW(k);
          }
      }
    return std::sqrt(e2);
  }

  /// Part A/B: one level of the semi-infinite-body problem; returns the
  /// relative L2 error ‖e‖ / (Δθ √|Ω|).
  template <int dim>
  double
  semi_infinite_level(unsigned int nx, unsigned int n_steps, unsigned int &max_newton, bool lumped)
  {
    // Cells of aspect ratio 1 (H = h): the mesh resolves the cross-section
    // as finely as the axis, so the 1D solution is approximated isotropically.
    const double L = 3e-3, H = L / nx, T_end = 0.02, theta0 = 293.15, theta_s = 693.15;
    ThermalParameters p;
    p.prescribed_temperature[0] = theta_s; // x = 0 (box id 0)
    p.lumped_capacity           = lumped;
    Triangulation<dim> tria;
    make_bar(tria, L, H, nx);
    HeatEquation<dim> heat(p);
    heat.setup(tria);
    std::vector<double> T(tria.n_vertices(), theta0);
    const double        dt = T_end / n_steps;
    max_newton             = 0;
    for (unsigned int s = 0; s < n_steps; ++s)
      {
        const ThermalReport r = heat.solve(dt, {}, T);
        if (!r.converged)
          {
            std::printf("step %u failed: %s\n", s, r.failure.c_str());
            return 1e30;
          }
        max_newton = std::max(max_newton, r.iterations);
      }
    // Which linear solver served (the error checks cover both): Jacobi–
    // BiCGStab where capacity dominates, the UMFPACK fallback for large Δt.
    std::printf("   linear solves: %u iterative, %u direct\n", heat.iterative_solves, heat.direct_solves);
    const double kappa = p.diffusivity();
    const auto   exact = [&](double x) { return theta0 + (theta_s - theta0) * std::erfc(x / (2 * std::sqrt(kappa * T_end))); };
    double volume = L;
    for (unsigned int d = 1; d < dim; ++d)
      volume *= H;
    return l2_error(heat, T, exact) / ((theta_s - theta0) * std::sqrt(volume));
  }

  template <int dim>
  void
  convergence_study(const std::vector<unsigned int> &nx, unsigned int steps0, double rate_tol, bool lumped = false)
  {
    std::printf("== %s: %uD semi-infinite body, step temperature at x = 0, dt ~ h^2, %s capacity\n",
                dim == 2 ? "A" : "B", dim, lumped ? "lumped" : "consistent");
    std::vector<double> err;
    for (unsigned int l = 0; l < nx.size(); ++l)
      {
        const unsigned int steps = steps0 * (1u << (2 * l));
        unsigned int       newton;
        const auto         t0 = std::chrono::steady_clock::now();
        err.push_back(semi_infinite_level<dim>(nx[l], steps, newton, lumped));
        const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        std::printf("   nx = %4u  h = %.3e m  steps = %5u  dt = %.3e s  rel. L2 error = %.4e  max Newton its = %u"
                    "  (%.2f s)\n",
                    nx[l], 3e-3 / nx[l], steps, 0.02 / steps, err.back(), newton, sec);
        if (newton != 1)
          {
            std::printf("   constant data must converge in 1 Newton iteration: FAIL\n");
            ++failures;
          }
      }
    for (unsigned int l = 1; l < err.size(); ++l)
      {
        const double rate = std::log(err[l - 1] / err[l]) / std::log(double(nx[l]) / nx[l - 1]);
        // Pre-asymptotic coarse pairs are reported, the finest two asserted.
        const bool asserted = l + 2 >= err.size();
        char       what[128];
        std::snprintf(what, sizeof what, "   rate h=%.2e -> %.2e%s", 3e-3 / nx[l - 1], 3e-3 / nx[l],
                      asserted ? " (asserted)" : "");
        if (asserted)
          check(std::abs(rate - 2.0) <= rate_tol, what, rate, 2.0, rate_tol);
        else
          std::printf("%-60s value % .6e\n", what, rate);
      }
  }

  /// Time refinement alone on a fine mesh: backward Euler is first order.
  void
  time_study()
  {
    std::printf("== A2: 2D semi-infinite body, nx = 240 fixed, dt halved: backward Euler rate 1\n");
    const std::vector<unsigned int> steps = {4, 8, 16, 32, 64};
    std::vector<double>             err;
    for (const unsigned int n : steps)
      {
        unsigned int newton;
        err.push_back(semi_infinite_level<2>(240, n, newton, false));
        std::printf("   steps = %3u  dt = %.3e s  rel. L2 error = %.4e\n", n, 0.02 / n, err.back());
      }
    for (unsigned int l = 1; l < err.size(); ++l)
      {
        const double rate     = std::log2(err[l - 1] / err[l]);
        const bool   asserted = l + 2 >= err.size();
        char         what[128];
        std::snprintf(what, sizeof what, "   rate in dt, %u -> %u steps%s", steps[l - 1], steps[l],
                      asserted ? " (asserted)" : "");
        if (asserted)
          check(std::abs(rate - 1.0) <= 0.15, what, rate, 1.0, 0.15);
        else
          std::printf("%-60s value % .6e\n", what, rate);
      }
  }

  template <int dim>
  void
  part_c(bool lumped)
  {
    std::printf("== C: flux in at x = 0, convection out at x = L (%uD), %s capacity\n", dim,
                lumped ? "lumped" : "consistent");
    const double L = 1e-3, H = 1e-4, q_in = 1e6, h = 1e4, T_inf = 300.0;
    ThermalParameters p;
    p.prescribed_flux[0] = -q_in; // q̄ = −k∇θ·n > 0 leaves; here heat enters
    p.convection[1]      = Convection{h, T_inf};
    p.lumped_capacity    = lumped;
    Triangulation<dim> tria;
    make_bar(tria, L, H, 10);
    HeatEquation<dim> heat(p);
    heat.setup(tria);
    std::vector<double> T(tria.n_vertices(), 293.15);
    // Transient with a uniform source: energy balance per step.
    const std::vector<double> D(tria.n_active_cells() * heat.n_q_points(), 5e9);
    double max_balance = 0;
    for (unsigned int s = 0; s < 20; ++s)
      {
        const double        e0 = heat.heat_content(T);
        const ThermalReport r  = heat.solve(1e-3, D, T);
        const double        e1 = heat.heat_content(T);
        const double bal = std::abs((e1 - e0) - (r.heat_generated - r.heat_lost)) /
                           (std::abs(r.heat_generated) + std::abs(r.heat_lost));
        max_balance = std::max(max_balance, bal);
        if (!r.converged || r.iterations != 1)
          {
            std::printf("   step %u: converged %d in %u iterations: FAIL\n", s, r.converged, r.iterations);
            ++failures;
          }
      }
    check(max_balance < 1e-9, "   |dE - (Q_gen - Q_lost)| / (|Q_gen|+|Q_lost|), max over 20 steps", max_balance, 0,
          1e-9);
    // Steady state without source: linear profile θ = T∞ + q/h + q(L − x)/k.
    double max_err = 0;
    for (unsigned int s = 0; s < 3; ++s)
      heat.solve(1e9, {}, T);
    for (unsigned int v = 0; v < tria.n_vertices(); ++v)
      {
        const double x     = tria.get_vertices()[v][0];
        const double exact = T_inf + q_in / h + q_in * (L - x) / p.conductivity;
        max_err            = std::max(max_err, std::abs(T[v] - exact) / (exact - T_inf));
      }
    check(max_err < 1e-6, "   steady linear profile, max nodal rel. error", max_err, 0, 1e-6);
  }

  /// k = k0 (1 + β(θ − θr)), constant ρc.
  class LinearConductivity : public ThermalMaterial
  {
  public:
    LinearConductivity(double rho_c, double k0, double beta, double theta_r)
      : rho_c(rho_c), k0(k0), beta(beta), theta_r(theta_r) {}
    double capacity(double) const override { return rho_c; }
    double capacity_derivative(double) const override { return 0; }
    double conductivity(double t) const override { return k0 * (1 + beta * (t - theta_r)); }
    double conductivity_derivative(double) const override { return k0 * beta; }
    double rho_c, k0, beta, theta_r;
  };

  /// Part D on one mesh; returns the max nodal error vs the exact solution.
  double
  part_d_level(unsigned int nx)
  {
    const double L = 1e-3, H = L / nx, T_a = 300, T_b = 900, beta = 2e-3, k0 = 14;
    ThermalParameters p;
    p.prescribed_temperature[0] = T_a;
    p.prescribed_temperature[1] = T_b;
    p.residual_tolerance        = 1e-13;
    Triangulation<2> tria;
    make_bar(tria, L, H, nx);
    HeatEquation<2> heat(p);
    heat.set_material(std::make_shared<LinearConductivity>(p.heat_capacity, k0, beta, T_a));
    heat.setup(tria);
    std::vector<double> T(tria.n_vertices(), T_a);
    const ThermalReport r = heat.solve(1e9, {}, T); // steady
    std::printf("   nx = %u: Newton iterations %u, relative residuals:", nx, r.iterations);
    for (const double x : r.residuals)
      std::printf(" %.2e", x);
    std::printf("\n");
    check(r.converged && r.iterations <= 7, "   converged, iterations", r.iterations, 7, 0);
    // Steady (Δt = 1e9 s): conduction dominates, Jacobi–BiCGStab does not
    // converge in its 50 iterations and every linear solve falls back to
    // UMFPACK (HeatEquation::solve_linear); the error checks below then
    // cover that path.
    std::printf("   linear solves: %u iterative, %u direct\n", heat.iterative_solves, heat.direct_solves);
    check(heat.direct_solves == r.iterations, "   steady: every linear solve by the direct fallback", heat.direct_solves,
          r.iterations, 0);
    // Quadratic: r_{k+1} <= C r_k^2 in the asymptotic range (r_k < 1e-3),
    // above round-off (r_{k+1} > 1e-13).
    unsigned int n_pairs = 0;
    double       worst   = 0;
    for (std::size_t i = 1; i + 1 < r.residuals.size(); ++i)
      if (r.residuals[i] < 1e-1 && r.residuals[i + 1] > 1e-13)
        {
          worst = std::max(worst, r.residuals[i + 1] / (r.residuals[i] * r.residuals[i]));
          ++n_pairs;
        }
    check(n_pairs >= 1 && worst < 10, "   quadratic convergence, max r_{k+1}/r_k^2 (asymptotic)", worst, 10, 0);
    // Kirchhoff transform: Φ(θ) = (θ−θr) + β(θ−θr)²/2 is linear in x.
    const double phi_b = (T_b - T_a) + 0.5 * beta * (T_b - T_a) * (T_b - T_a);
    double       max_err = 0;
    for (unsigned int v = 0; v < tria.n_vertices(); ++v)
      {
        const double x   = tria.get_vertices()[v][0];
        const double phi = phi_b * x / L;
        const double ex  = T_a + (std::sqrt(1 + 2 * beta * phi) - 1) / beta;
        max_err          = std::max(max_err, std::abs(T[v] - ex) / (T_b - T_a));
      }
    std::printf("   nx = %u: max nodal error vs Kirchhoff solution / (T_b - T_a) = %.4e\n", nx, max_err);
    return max_err;
  }

  void
  part_d()
  {
    std::printf("== D: temperature-dependent conductivity k = k0(1 + beta(theta - theta_r)), Newton\n");
    const double e1 = part_d_level(40), e2 = part_d_level(80);
    const double rate = std::log2(e1 / e2);
    check(e2 < 1e-4 && std::abs(rate - 2) < 0.3, "   nodal error rate in h (nx 40 -> 80)", rate, 2, 0.3);
  }
} // namespace

int
main(int argc, char **argv)
{
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  convergence_study<2>({15, 30, 60, 120, 240}, 4, 0.2);
  convergence_study<2>({30, 60, 120}, 16, 0.2, true);
  convergence_study<3>({10, 20, 40}, 4, 0.25);
  time_study();
  part_c<2>(false);
  part_c<2>(true);
  part_c<3>(false);
  part_d();
  std::printf("%s: %d failure(s)\n", failures ? "FAILED" : "PASSED", failures);
  return failures ? 1 : 0;
}
