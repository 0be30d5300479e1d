// Extending pfem_cut with a hardening law: the Swift power law below is
// defined and registered in this file only (one class + one macro line) and
// selected by name in "Constitutive model/J2 plasticity/Hardening law".
// Checks:
//  (a) it appears in the declared parameters (its subsection and entries in
//      --print-parameters' set, its name accepted by the selection) and its
//      parameters are checked like the built-in ones (input error naming
//      "Constitutive model/J2 plasticity/Swift/K");
//  (b) flow_stress and ∂σ_y/∂ξ against central finite differences
//      (relative 1e-7), ∂σ_y/∂ξ̇ = ∂σ_y/∂θ = 0;
//  (c) the homogeneous 3D uniaxial scene (prm/validation/uniaxial_3d.prm,
//      tension to ε = 1) runs with it, and the axial Kirchhoff stress
//      τ = σ J matches the continuum uniaxial solution of the model with
//      this law (UniaxialSolution below) at every step within
//      TOL_ANALYTICAL (the time-discretization error of the 100 steps), and
//      the same model at one point with 16 substeps per step within
//      TOL_ANALYTICAL_FINE (first-order convergence to that solution).
#include <pfem_cut/base/input_error.h>
#include <pfem_cut/constitutive/constitutive_model.h>
#include <pfem_cut/constitutive/hardening_law.h>
#include <pfem_cut/core/simulator.h>

#include <deal.II/base/mpi.h>

#include "one_point.h"
#include "scene_runner.h"

#include <cmath>
#include <iostream>
#include <sstream>
#include <tuple>

namespace my_laws
{
  using namespace pfem_cut;

  /// Swift's power law σ_y = K (ε0 + ξ)ⁿ (rate- and temperature-independent).
  class SwiftHardening : public HardeningLaw
  {
  public:
    SwiftHardening(double K, double eps0, double n) : K(K), eps0(eps0), n(n) {}

    FlowStress
    flow_stress(double xi, double, double) const override
    {
      const double base = eps0 + std::max(xi, 0.0);
      const double s    = K * std::pow(base, n);
      return {s, n * s / base, 0.0, 0.0};
    }
    double initial_yield_stress() const override { return K * std::pow(eps0, n); }

    static constexpr const char *parameter_subsection = "Swift";
    static void
    declare_parameters(ParameterHandler &prm)
    {
      prm.declare_entry("K", "1200e6", Patterns::Double(), "Strength coefficient K [Pa].");
      prm.declare_entry("Reference strain", "0.01", Patterns::Double(), "ε0 [-].");
      prm.declare_entry("Exponent", "0.2", Patterns::Double(), "n [-].");
    }
    static std::unique_ptr<HardeningLaw>
    create(ParameterHandler &prm)
    {
      const double K = prm.get_double("K"), e0 = prm.get_double("Reference strain"), n = prm.get_double("Exponent");
      require_input(K > 0, "K", "must be > 0");
      require_input(e0 > 0, "Reference strain", "must be > 0");
      require_input(n >= 0 && n <= 1, "Exponent", "must lie in [0, 1]");
      return std::make_unique<SwiftHardening>(K, e0, n);
    }

  private:
    double K, eps0, n;
  };

  PFEM_CUT_REGISTER_HARDENING_LAW(SwiftHardening, "swift power law", "Swift's power law σ_y = K (ε0 + ξ)ⁿ")
} // namespace my_laws

namespace
{
  using namespace pfem_cut;
  constexpr double K = 1200e6, eps0 = 0.01, n_exp = 0.2, E = 210e9;
  // The backward-Euler return is first order in the strain step: 1.4e-3 at the
  // scene's Δε = 0.017, 9e-5 with 16 substeps (measured).
  constexpr double TOL_FD = 1e-7, TOL_ANALYTICAL = 2e-3, TOL_ANALYTICAL_FINE = 2e-4;

  bool
  check(bool ok, const std::string &what)
  {
    std::cout << (ok ? "PASS " : "FAIL ") << what << std::endl;
    return ok;
  }

  /// (a) The law is in the program's parameter set and checked on input.
  bool
  check_declared()
  {
    ParameterHandler prm;
    declare_all_parameters(prm);
    std::ostringstream printed;
    prm.print_parameters(printed, ParameterHandler::PRM);
    const std::string text = printed.str();
    bool ok = check(text.find("subsection Swift") != std::string::npos &&
                      text.find("set Reference strain") != std::string::npos &&
                      text.find("'swift power law'") != std::string::npos,
                    "(a) subsection Swift and the law's name in the printed parameters");
    bool accepted = true;
    prm.enter_subsection("Constitutive model");
    prm.enter_subsection("J2 plasticity");
    try
      {
        prm.set("Hardening law", std::string("swift power law"));
      }
    catch (...)
      {
        accepted = false;
      }
    prm.enter_subsection("Swift");
    prm.set("K", "-1");
    prm.leave_subsection();
    prm.leave_subsection();
    prm.leave_subsection();
    ok = check(accepted, "(a) 'Hardening law = swift power law' accepted by the selection") && ok;
    std::string parameter;
    try
      {
        ConstitutiveModelFactory::create(prm);
      }
    catch (const InputError &e)
      {
        parameter = e.parameter;
      }
    return check(parameter == "Constitutive model/J2 plasticity/Swift/K",
                 "(a) K = -1 rejected, naming '" + parameter + "'") && ok;
  }

  /// (b) Derivatives against central differences.
  bool
  check_derivatives()
  {
    ParameterHandler prm;
    HardeningLawFactory::declare_parameters(prm);
    prm.set("Hardening law", "swift power law");
    const auto law   = HardeningLawFactory::create(prm);
    double     worst = 0, other = 0;
    for (const double xi : {1e-3, 0.05, 0.3, 1.0, 3.0})
      {
        const FlowStress y = law->flow_stress(xi, 10.0, 500.0);
        const double     h = 1e-6 * (eps0 + xi);
        const double     fd_xi = (law->flow_stress(xi + h, 10.0, 500.0).value - law->flow_stress(xi - h, 10.0, 500.0).value) / (2 * h);
        const double     exact = K * std::pow(eps0 + xi, n_exp);
        worst = std::max({worst, std::abs(y.d_xi - fd_xi) / std::abs(y.d_xi), std::abs(y.value - exact) / exact});
        other = std::max({other, std::abs(y.d_xi_rate), std::abs(y.d_temperature)});
      }
    std::cout << "  flow stress: max relative error of σ_y and ∂σ_y/∂ξ " << worst << std::endl;
    return check(worst < TOL_FD && other == 0, "(b) σ_y, ∂σ_y/∂ξ against the formula and central differences (1e-7)");
  }

  /**
   * The uniaxial (τ_lateral = 0) response of finite-strain J2 plasticity
   * with the Neo-Hooke W̄ and U(J) = ½κ ln²J (Table 1) on the yield surface,
   * as the log strain ε(ξ) at which the plastic strain is ξ:
   *  * Kirchhoff stress τ = σ_y(ξ) (√(3/2)|s| = σ_y, s the deviator of τ);
   *  * b̄ᵉ = diag(B, B^{-1/2}, B^{-1/2}), τ = μ(B − B^{-1/2}) (s = μ dev b̄ᵉ);
   *  * ln J = τ/(3κ) (p = κ ln J = τ/3);
   *  * the flow rule L_v b̄ᵉ = −⅔ γ̇ tr(b̄ᵉ) n + α1, ξ̇ = √⅔ γ̇, with α
   *    such that det b̄ᵉ stays 1 (the continuum form of Simo's update with
   *    the spherical correction, J2Plasticity::update): the isochoric
   *    axial stretching at constant b̄ᵉ is ξ̇ (B + 2c)/(2B + c), c = B^{-1/2};
   * so ε(ξ) = ∫₀^ξ (B + 2c)/(2B + c) dξ + ½ ln B + ln J/3 (Simpson's rule).
   */
  struct UniaxialSolution
  {
    double mu = E / (2 * 1.3), kappa = E / (3 * (1 - 2 * 0.3));

    double
    tau(double xi) const
    {
      return K * std::pow(eps0 + xi, n_exp);
    }
    double
    B(double t) const
    {
      double b = 1 + t / mu;
      for (unsigned int it = 0; it < 50; ++it)
        b -= (mu * (b - 1 / std::sqrt(b)) - t) / (mu * (1 + 0.5 * std::pow(b, -1.5)));
      return b;
    }
    double
    plastic_rate(double xi) const
    {
      const double b = B(tau(xi)), c = 1 / std::sqrt(b);
      return (b + 2 * c) / (2 * b + c);
    }
    double
    strain(double xi) const
    {
      const unsigned int m = 2000; // Simpson intervals (even)
      const double       h = xi / m;
      double             sum = plastic_rate(0) + plastic_rate(xi);
      for (unsigned int i = 1; i < m; ++i)
        sum += (i % 2 ? 4 : 2) * plastic_rate(i * h);
      const double t = tau(xi);
      return sum * h / 3 + 0.5 * std::log(B(t)) + t / (9 * kappa);
    }
    /// τ at log strain ε (plastic: ε above the first yield).
    double
    tau_at_strain(double eps) const
    {
      double lo = 0, hi = eps;
      for (unsigned int it = 0; it < 60; ++it)
        (strain(0.5 * (lo + hi)) < eps ? lo : hi) = 0.5 * (lo + hi);
      return tau(0.5 * (lo + hi));
    }
  };

  /// (c) The uniaxial scene with the law.
  bool
  check_scene()
  {
    const int rc = testing::run_scene("prm/validation/uniaxial_3d.prm", "custom_hardening_law",
                                      {"Constitutive model/J2 plasticity/Hardening law=swift power law"});
    if (!check(rc == 0, "(c) the 3D uniaxial scene runs with the Swift law"))
      return false;
    const testing::Table stats = testing::read_csv("custom_hardening_law/statistics.csv");
    const auto time = stats.column("time"), ry = stats.column("reaction_3_y"), ux = stats.column("validation_value");
    const double L = 1e-3, v = 1.0;
    const UniaxialSolution exact;
    double       worst = 0, final_tau = 0;
    for (unsigned int i = 0; i < time.size(); ++i)
      {
        const double ax = 1 + v * time[i] / L, lat = 1 + ux[i] / L;
        const double tau = ry[i] / (L * L * lat * lat) * (ax * lat * lat); // σ J
        worst            = std::max(worst, std::abs(tau - exact.tau_at_strain(std::log(ax))) / tau);
        final_tau        = tau;
      }
    // The same model at one point with 16 substeps per step: the deviation
    // of the scene from the continuum solution is the time discretization.
    ParameterHandler prm;
    declare_all_parameters(prm);
    prm.enter_subsection("Constitutive model");
    prm.enter_subsection("J2 plasticity");
    prm.set("Hardening law", "swift power law");
    prm.leave_subsection();
    prm.leave_subsection();
    const auto        model = ConstitutiveModelFactory::create(prm);
    testing::OnePoint fine{*model, 3};
    const double      dt = time[0], sub = 16;
    double            worst_fine = 0;
    for (unsigned int i = 0; i < time.size(); ++i)
      {
        double sigma = 0, lat = 1;
        for (unsigned int k = 1; k <= sub; ++k)
          std::tie(sigma, lat) = fine.step(1 + v * (time[i] - dt + k * dt / sub) / L, dt / sub);
        const double ax  = 1 + v * time[i] / L;
        const double tau = sigma * ax * lat * lat;
        worst_fine       = std::max(worst_fine, std::abs(tau - exact.tau_at_strain(std::log(ax))) / tau);
      }
    std::cout << "  one point, 16 substeps: max relative deviation " << worst_fine << std::endl;
    std::cout << "  uniaxial: " << time.size() << " steps, final τ = " << final_tau
              << " Pa, max relative deviation from the uniaxial solution " << worst << std::endl;
    const bool fine_ok = check(worst_fine < TOL_ANALYTICAL_FINE,
                               "(c) one point, 16 substeps per step: = uniaxial solution at every step (2e-4)");
    return check(time.size() == 100 && worst < TOL_ANALYTICAL,
                 "(c) scene's axial Kirchhoff stress = uniaxial solution at every step (2e-3)") && fine_ok;
  }
} // namespace

int
main(int argc, char **argv)
{
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  bool ok = check_declared();
  ok      = check_derivatives() && ok;
  ok      = check_scene() && ok;
  return ok ? 0 : 1;
}
