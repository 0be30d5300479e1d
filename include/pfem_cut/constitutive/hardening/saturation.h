#pragma once

#include <pfem_cut/constitutive/hardening_law.h>

namespace pfem_cut
{
  /// Simo's saturation law: σ_y = σ0 + (σ∞ − σ0)(1 − e^{−δξ}) + H ξ.
  class SaturationHardening : public HardeningLaw
  {
  public:
    SaturationHardening(double sigma0, double sigma_inf, double H, double delta);
    FlowStress flow_stress(double xi, double, double) const override;
    double initial_yield_stress() const override { return sigma0; }

    static constexpr const char *parameter_subsection = "Saturation";
    static void declare_parameters(ParameterHandler &prm);
    static std::unique_ptr<HardeningLaw> create(ParameterHandler &prm);

  private:
    double sigma0, sigma_inf, H, delta;
  };
} // namespace pfem_cut
