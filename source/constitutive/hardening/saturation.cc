#include <pfem_cut/constitutive/hardening/saturation.h>
#include <pfem_cut/base/input_error.h>

#include <cmath>

namespace pfem_cut
{
  SaturationHardening::SaturationHardening(double sigma0, double sigma_inf, double H, double delta)
    : sigma0(sigma0), sigma_inf(sigma_inf), H(H), delta(delta)
  {}

  void
  SaturationHardening::declare_parameters(ParameterHandler &prm)
  {
    prm.declare_entry("Initial yield stress", "860e6", Patterns::Double(), "σ0 [Pa].");
    prm.declare_entry("Saturation yield stress", "1200e6", Patterns::Double(), "σ∞ [Pa].");
    prm.declare_entry("Linear hardening modulus", "0", Patterns::Double(), "H [Pa].");
    prm.declare_entry("Saturation exponent", "16.93", Patterns::Double(), "δ [-].");
  }

  std::unique_ptr<HardeningLaw>
  SaturationHardening::create(ParameterHandler &prm)
  {
    const double s0 = prm.get_double("Initial yield stress");
    const double si = prm.get_double("Saturation yield stress");
    const double H  = prm.get_double("Linear hardening modulus");
    const double d  = prm.get_double("Saturation exponent");
    require_input(s0 > 0, "Initial yield stress", "must be > 0");
    require_input(si >= s0, "Saturation yield stress", "must be >= the initial yield stress");
    require_input(d >= 0, "Saturation exponent", "must be >= 0");
    return std::make_unique<SaturationHardening>(s0, si, H, d);
  }

  FlowStress
  SaturationHardening::flow_stress(double xi, double, double) const
  {
    const double e = std::exp(-delta * xi);
    return {sigma0 + (sigma_inf - sigma0) * (1.0 - e) + H * xi,
            (sigma_inf - sigma0) * delta * e + H, 0.0};
  }

  PFEM_CUT_REGISTER_HARDENING_LAW(SaturationHardening, "saturation",
                                  "Simo's saturation law σ_y = σ0 + (σ∞ − σ0)(1 − exp(−δξ)) + H ξ")
} // namespace pfem_cut
