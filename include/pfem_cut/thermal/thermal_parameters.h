#pragma once

#include <deal.II/base/parameter_handler.h>

#include <map>
#include <memory>
#include <string>
#include <utility>

namespace pfem_cut
{
  using namespace dealii;

  /**
   * Heat capacity per unit volume ρc(θ) and conductivity k(θ) of the
   * workpiece, with their derivatives so that the heat-equation Newton
   * (Section 2.3) keeps its quadratic convergence when they depend on θ.
   *
   * The paper keeps both constant (Table 4, "Conductivity and specific heat
   * does not depend on temperature"), which is ConstantThermalMaterial. A
   * temperature-dependent material is one derived class overriding these
   * four functions, handed to HeatEquation::set_material() (doc/thermal.md).
   */
  class ThermalMaterial
  {
  public:
    virtual ~ThermalMaterial() = default;
    /// ρc [J/(m³K)] at temperature θ [K].
    virtual double capacity(double theta) const = 0;
    /// d(ρc)/dθ [J/(m³K²)].
    virtual double capacity_derivative(double theta) const = 0;
    /// k [W/(mK)] at temperature θ [K].
    virtual double conductivity(double theta) const = 0;
    /// dk/dθ [W/(mK²)].
    virtual double conductivity_derivative(double theta) const = 0;
    /// True if all derivatives vanish: the residual is linear in θ.
    virtual bool is_constant() const { return false; }
  };

  /// The paper's material: ρc and k independent of θ (Table 4).
  class ConstantThermalMaterial : public ThermalMaterial
  {
  public:
    ConstantThermalMaterial(double rho_c, double k) : rho_c(rho_c), k(k) {}
    double capacity(double) const override { return rho_c; }
    double capacity_derivative(double) const override { return 0.0; }
    double conductivity(double) const override { return k; }
    double conductivity_derivative(double) const override { return 0.0; }
    bool   is_constant() const override { return true; }

  private:
    double rho_c, k;
  };

  /// Convection to the ambient on one boundary: q·n = h (θ − T∞).
  struct Convection
  {
    double h     = 0.0; ///< film coefficient [W/(m²K)]
    double T_inf = 293.15; ///< ambient temperature [K]
  };

  /**
   * "subsection Thermal": switch, material data (Table 4), Taylor–Quinney
   * coefficient (Eq. 5), initial temperature and the thermal boundary
   * conditions of Eq. 2 by boundary id. A boundary listed nowhere is
   * adiabatic (q·n = 0), the paper's choice for the workpiece (no exchange
   * with the tool, Section 5.1).
   */
  struct ThermalParameters
  {
    bool   enabled             = false;
    double heat_capacity       = 3.5155e6; ///< ρc [J/(m³K)], Table 4
    double conductivity        = 14.0;     ///< k [W/(mK)], Table 4
    double taylor_quinney      = 0.9;      ///< χ of Eq. 5
    double initial_temperature = 293.15;   ///< θ(t=0) [K], = T0 of Table 4
    bool   lumped_capacity     = false;    ///< row-sum lumping of ∫ρc N Nᵀ
    /// Heat source of Eq. 5 with σ_y at θ_{n+1} (backward Euler, bounded by
    /// T_melt for Johnson–Cook) instead of at θ_n, the mechanics' temperature.
    bool   source_at_end_of_step = false;
    unsigned int max_iterations     = 10;
    double       residual_tolerance = 1e-10;

    /// Γ_Dθ: boundary id → prescribed temperature θ̄ [K].
    std::map<unsigned int, double> prescribed_temperature;
    /// Γ_Nθ: boundary id → prescribed outward flux q̄ = −k∇θ·n [W/m²].
    std::map<unsigned int, double> prescribed_flux;
    /// Γ_Nθ: boundary id → convection (h, T∞).
    std::map<unsigned int, Convection> convection;

    static void declare_parameters(ParameterHandler &prm);
    /// Reads and validates "subsection Thermal"; throws InputError naming
    /// "Thermal/<entry>" on a bad value.
    void parse_parameters(ParameterHandler &prm);
    /// Validates the values set in this struct (parse_parameters calls it;
    /// code that fills the struct directly may call it too).
    void check() const;

    /// κ = k/ρc [m²/s] at the constant values.
    double diffusivity() const { return conductivity / heat_capacity; }
  };
} // namespace pfem_cut
