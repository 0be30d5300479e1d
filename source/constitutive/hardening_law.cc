#include <pfem_cut/constitutive/hardening_law.h>
#include <pfem_cut/base/input_error.h>

#include <algorithm>
#include <cmath>

namespace pfem_cut
{
  void
  HardeningLaw::declare_parameters(ParameterHandler &prm)
  {
    prm.declare_entry("Hardening law", "johnson cook",
                      Patterns::Selection("linear|saturation|johnson cook"),
                      "Isotropic hardening law σ_y(ξ, ξ̇, θ).");
    prm.enter_subsection("Linear");
    prm.declare_entry("Initial yield stress", "860e6", Patterns::Double(), "σ0 [Pa].");
    prm.declare_entry("Hardening modulus", "0", Patterns::Double(), "H [Pa]: σ_y = σ0 + H ξ.");
    prm.leave_subsection();
    prm.enter_subsection("Saturation");
    prm.declare_entry("Initial yield stress", "860e6", Patterns::Double(), "σ0 [Pa].");
    prm.declare_entry("Saturation yield stress", "1200e6", Patterns::Double(), "σ∞ [Pa].");
    prm.declare_entry("Linear hardening modulus", "0", Patterns::Double(), "H [Pa].");
    prm.declare_entry("Saturation exponent", "16.93", Patterns::Double(), "δ [-].");
    prm.leave_subsection();
    prm.enter_subsection("Johnson-Cook");
    prm.declare_entry("A", "860e6", Patterns::Double(), "Initial yield stress A [Pa] (Table 4).");
    prm.declare_entry("B", "683e6", Patterns::Double(), "Hardening modulus B [Pa] (Table 4).");
    prm.declare_entry("n", "0.47", Patterns::Double(), "Hardening exponent n (Table 4).");
    prm.declare_entry("C", "0.035", Patterns::Double(), "Strain-rate constant C (Table 4).");
    prm.declare_entry("Reference strain rate", "1", Patterns::Double(),
                      "ξ̇_ref [1/s]. Not given in the paper; 1/s is the usual choice.");
    prm.declare_entry("m", "1", Patterns::Double(), "Thermal softening exponent m (Table 4).");
    prm.declare_entry("T0", "293.15", Patterns::Double(), "Reference (room) temperature T0 [K].");
    prm.declare_entry("Tmelt", "1793", Patterns::Double(), "Melting temperature Tmelt [K].");
    prm.leave_subsection();
  }

  std::unique_ptr<HardeningLaw>
  HardeningLaw::create(ParameterHandler &prm)
  {
    const std::string law = prm.get("Hardening law");
    if (law == "linear")
      {
        prm.enter_subsection("Linear");
        const double s0 = prm.get_double("Initial yield stress");
        const double H  = prm.get_double("Hardening modulus");
        prm.leave_subsection();
        require_input(s0 > 0, "Linear/Initial yield stress", "must be > 0");
        return std::make_unique<LinearHardening>(s0, H);
      }
    if (law == "saturation")
      {
        prm.enter_subsection("Saturation");
        const double s0 = prm.get_double("Initial yield stress");
        const double si = prm.get_double("Saturation yield stress");
        const double H  = prm.get_double("Linear hardening modulus");
        const double d  = prm.get_double("Saturation exponent");
        prm.leave_subsection();
        require_input(s0 > 0, "Saturation/Initial yield stress", "must be > 0");
        require_input(si >= s0, "Saturation/Saturation yield stress", "must be >= the initial yield stress");
        require_input(d >= 0, "Saturation/Saturation exponent", "must be >= 0");
        return std::make_unique<SaturationHardening>(s0, si, H, d);
      }
    prm.enter_subsection("Johnson-Cook");
    JohnsonCookHardening::Constants c{prm.get_double("A"), prm.get_double("B"),
                                      prm.get_double("n"), prm.get_double("C"),
                                      prm.get_double("Reference strain rate"),
                                      prm.get_double("m"), prm.get_double("T0"),
                                      prm.get_double("Tmelt")};
    prm.leave_subsection();
    require_input(c.A > 0, "Johnson-Cook/A", "must be > 0");
    require_input(c.B >= 0, "Johnson-Cook/B", "must be >= 0");
    require_input(c.n > 0, "Johnson-Cook/n", "must be > 0");
    require_input(c.C >= 0, "Johnson-Cook/C", "must be >= 0");
    require_input(c.reference_rate > 0, "Johnson-Cook/Reference strain rate", "must be > 0");
    require_input(c.m > 0, "Johnson-Cook/m", "must be > 0");
    require_input(c.Tmelt > c.T0, "Johnson-Cook/Tmelt", "must be > T0");
    return std::make_unique<JohnsonCookHardening>(c);
  }

  LinearHardening::LinearHardening(double sigma0, double H) : sigma0(sigma0), H(H) {}

  FlowStress
  LinearHardening::flow_stress(double xi, double, double) const
  {
    return {sigma0 + H * xi, H, 0.0};
  }

  SaturationHardening::SaturationHardening(double sigma0, double sigma_inf, double H, double delta)
    : sigma0(sigma0), sigma_inf(sigma_inf), H(H), delta(delta)
  {}

  FlowStress
  SaturationHardening::flow_stress(double xi, double, double) const
  {
    const double e = std::exp(-delta * xi);
    return {sigma0 + (sigma_inf - sigma0) * (1.0 - e) + H * xi,
            (sigma_inf - sigma0) * delta * e + H, 0.0};
  }

  JohnsonCookHardening::JohnsonCookHardening(const Constants &c) : c(c) {}

  FlowStress
  JohnsonCookHardening::flow_stress(double xi, double xi_rate, double temperature) const
  {
    const double xi_p    = std::max(xi, 0.0);
    const double b_xi_n  = xi_p > 0.0 || c.n == 0.0 ? c.B * std::pow(xi_p, c.n) : 0.0; // pow(0, n > 0) = 0
    const double strain  = c.A + b_xi_n;
    // ∂(Bξⁿ)/∂ξ = n Bξⁿ/ξ (one pow less) is unbounded at ξ = 0 for n < 1;
    // the return mapping is bracketed and never evaluates it there at
    // convergence.
    double d_strain = xi_p > 0.0 ? c.n * b_xi_n / xi_p : 0.0;
    if (xi_p == 0.0)
      d_strain = c.n < 1.0 ? 1e30 : (c.n == 1.0 ? c.B : 0.0);
    const bool   rate_active = xi_rate > c.reference_rate;
    const double rate   = rate_active ? 1.0 + c.C * std::log(xi_rate / c.reference_rate) : 1.0;
    const double d_rate = rate_active ? c.C / xi_rate : 0.0;
    const double theta  = std::clamp((temperature - c.T0) / (c.Tmelt - c.T0), 0.0, 1.0);
    const double theta_m = c.m == 1.0 ? theta : (theta > 0.0 ? std::pow(theta, c.m) : 0.0);
    const double soft    = 1.0 - theta_m;
    // ∂soft/∂θ inside (T0, Tmelt), where θ* > 0 (m θ*^(m−1) = m θ*^m / θ*,
    // one pow less); 0 where θ* is clamped.
    const bool   in_range = temperature > c.T0 && temperature < c.Tmelt;
    const double d_soft   = in_range ? -(c.m == 1.0 ? 1.0 : c.m * theta_m / theta) / (c.Tmelt - c.T0) : 0.0;
    return {strain * rate * soft, d_strain * rate * soft, strain * d_rate * soft, strain * rate * d_soft};
  }
} // namespace pfem_cut
