#pragma once

#include <deal.II/base/parameter_handler.h>

#include <memory>
#include <string>

namespace pfem_cut
{
  using namespace dealii;

  /// Flow stress σ_y and its partial derivatives at one point.
  struct FlowStress
  {
    double value      = 0.0; ///< σ_y
    double d_xi       = 0.0; ///< ∂σ_y/∂ξ
    double d_xi_rate  = 0.0; ///< ∂σ_y/∂ξ̇
    double d_temperature = 0.0; ///< ∂σ_y/∂θ (thermal softening)
  };

  /**
   * An isotropic hardening law σ_y(ξ, ξ̇, θ) (Table 1 (iii)). Small classes,
   * one per law, chosen by name in "Constitutive model/J2 plasticity/Hardening
   * law".
   */
  class HardeningLaw
  {
  public:
    virtual ~HardeningLaw() = default;
    virtual FlowStress flow_stress(double xi, double xi_rate, double temperature) const = 0;
    /// Initial yield stress at the reference rate and temperature, for scales.
    virtual double initial_yield_stress() const = 0;

    /// Declares every law's subsection inside the current subsection.
    static void declare_parameters(ParameterHandler &prm);
    /// Creates the law named by "Hardening law" and parses its subsection.
    static std::unique_ptr<HardeningLaw> create(ParameterHandler &prm);
  };

  /// σ_y = σ0 + H ξ.
  class LinearHardening : public HardeningLaw
  {
  public:
    LinearHardening(double sigma0, double H);
    FlowStress flow_stress(double xi, double, double) const override;
    double initial_yield_stress() const override { return sigma0; }

  private:
    double sigma0, H;
  };

  /// Simo's saturation law: σ_y = σ0 + (σ∞ − σ0)(1 − e^{−δξ}) + H ξ.
  class SaturationHardening : public HardeningLaw
  {
  public:
    SaturationHardening(double sigma0, double sigma_inf, double H, double delta);
    FlowStress flow_stress(double xi, double, double) const override;
    double initial_yield_stress() const override { return sigma0; }

  private:
    double sigma0, sigma_inf, H, delta;
  };

  /**
   * Johnson–Cook (Table 1, with the rate constant C of Table 4):
   *   σ_y = (A + B ξⁿ)(1 + C ln(ξ̇/ξ̇_ref))(1 − θ*ᵐ),  θ* = (θ − T0)/(Tmelt − T0).
   * Conventions (doc/theory.md): the rate factor is floored at 1, i.e.
   * ξ̇ < ξ̇_ref gives no rate term (no negative logarithm); θ* is clamped to
   * [0, 1], so at and above Tmelt the flow stress is zero.
   */
  class JohnsonCookHardening : public HardeningLaw
  {
  public:
    struct Constants
    {
      double A, B, n, C, reference_rate, m, T0, Tmelt;
    };
    explicit JohnsonCookHardening(const Constants &c);
    FlowStress flow_stress(double xi, double xi_rate, double temperature) const override;
    double initial_yield_stress() const override { return c.A; }
    const Constants &constants() const { return c; }

  private:
    Constants c;
  };
} // namespace pfem_cut
