#pragma once

#include <deal.II/base/parameter_handler.h>

#include <pfem_cut/base/plugin_registry.h>

#include <functional>
#include <map>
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
   * one per law, each registered with PFEM_CUT_REGISTER_HARDENING_LAW and
   * chosen by name in "Constitutive model/J2 plasticity/Hardening law".
   */
  class HardeningLaw
  {
  public:
    virtual ~HardeningLaw() = default;
    virtual FlowStress flow_stress(double xi, double xi_rate, double temperature) const = 0;
    /// Initial yield stress at the reference rate and temperature, for scales.
    virtual double initial_yield_stress() const = 0;
  };

  /**
   * Registry of hardening laws, like ConstitutiveModelFactory: each law
   * registers its name (the value of "Hardening law"), a description, the
   * name of its parameter subsection, a static declare_parameters and a
   * static create that parses that subsection.
   */
  class HardeningLawFactory
  {
  public:
    using Registry = PluginRegistry<HardeningLaw>;

    /// Registers a law whose parameters live in `subsection`; its input
    /// errors are reported as "<subsection>/<parameter>".
    static bool register_law(const std::string &name,
                             const std::string &subsection,
                             const std::string &description,
                             Registry::Declare  declare,
                             Registry::Create   create);

    /// Declares "Hardening law" (a selection of the registered names) and
    /// every law's subsection inside the current subsection.
    static void declare_parameters(ParameterHandler &prm);

    /// Creates the law named by "Hardening law" and parses its subsection.
    /// Input errors name the parameter as "<subsection>/<name>".
    static std::unique_ptr<HardeningLaw> create(ParameterHandler &prm);

    static std::string names_pattern() { return Registry::names_pattern(); }
  };

  extern template class PluginRegistry<HardeningLaw>;
} // namespace pfem_cut

/// Registers CLASS under NAME. CLASS needs a static
/// `const char *const parameter_subsection` (its subsection's name), a static
/// declare_parameters(ParameterHandler&) and a static
/// create(ParameterHandler&) returning std::unique_ptr<HardeningLaw>; both
/// are called inside that subsection.
#define PFEM_CUT_REGISTER_HARDENING_LAW(CLASS, NAME, DESCRIPTION)                                          \
  namespace                                                                                                \
  {                                                                                                        \
    const bool pfem_cut_registered_hardening_##CLASS = ::pfem_cut::HardeningLawFactory::register_law(      \
      NAME, CLASS::parameter_subsection, DESCRIPTION, &CLASS::declare_parameters, &CLASS::create);          \
  }
