#pragma once

#include <pfem_cut/constitutive/hardening_law.h>

namespace pfem_cut
{
  /// σ_y = σ0 + H ξ.
  class LinearHardening : public HardeningLaw
  {
  public:
    LinearHardening(double sigma0, double H);
    FlowStress flow_stress(double xi, double, double) const override;
    double initial_yield_stress() const override { return sigma0; }

    static constexpr const char *parameter_subsection = "Linear";
    static void declare_parameters(ParameterHandler &prm);
    static std::unique_ptr<HardeningLaw> create(ParameterHandler &prm);

  private:
    double sigma0, H;
  };
} // namespace pfem_cut
