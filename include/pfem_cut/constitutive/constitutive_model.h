#pragma once

#include <deal.II/base/parameter_handler.h>
#include <deal.II/base/tensor.h>

#include <pfem_cut/base/plugin_registry.h>
#include <pfem_cut/constitutive/material_state.h>
#include <pfem_cut/constitutive/state_layout.h>

#include <functional>
#include <map>
#include <memory>
#include <string>

namespace pfem_cut
{
  /**
   * Inputs of one stress update at one material point.
   */
  struct StrainIncrement
  {
    /// Relative deformation gradient f = ∂x_{n+1}/∂x_n (3x3).
    Tensor<2, 3> f;
    /// Time step Δt (for rates).
    double dt = 1.0;
    /// Temperature θ at the point (staggered: frozen during the mechanical
    /// step, Section 2.3).
    double temperature = 293.15;
    /// Does the caller need the tangent c_dev? False in a residual-only
    /// assembly: a model may then leave StressResponse::c_dev unset.
    bool need_tangent = true;
    /// Optional, for speed: det f and (det f)^{-2/3} where the caller knows
    /// them (det_f > 0), e.g. once per cell of a linear simplex, where f is
    /// constant; 0: ElasticPredictor computes them from f. Set both with f.
    double det_f = 0.0, det_f_m23 = 0.0;
    /// Does the caller read only the in-plane entries c_ijkl, i, j, k, l ∈
    /// {0, 1}, of c_dev (plane strain)? A model may then leave the others
    /// unset (9 of the 36 independent entries are needed).
    bool plane_tangent = false;
    /// Optional: this point's memo, which persists between calls within the
    /// caller's step (see StaticYieldMemo); null: nothing is memoized.
    StaticYieldMemo *memo = nullptr;
  };

  /**
   * Abstract constitutive model in the form the mixed u-p formulation needs
   * (Table 1 (iii)): the deviatoric Kirchhoff stress s and its tangent, from
   * the incremental deformation and the committed state. The volumetric
   * response is U(J) = ½κ ln²J, i.e. p = κ ln J, which enters through the
   * pressure equation (Eq. 1, second line), so a model supplies κ and μ.
   *
   * Trial/commit split: update() never touches the committed state; it writes
   * a trial state that the solver commits only when the step has converged.
   *
   * A new model is one class derived from this plus one line
   * PFEM_CUT_REGISTER_CONSTITUTIVE_MODEL(Class, "name", "description").
   * See doc/adding_a_constitutive_model.md.
   */
  class ConstitutiveModel
  {
  public:
    virtual ~ConstitutiveModel() = default;

    /// Read this model's subsection; throws ExcMessage on invalid values.
    virtual void parse_parameters(ParameterHandler &prm) = 0;

    /// Stress update: committed state → (trial state, s, c_dev).
    virtual void update(const StrainIncrement &increment,
                        const MaterialState   &committed,
                        MaterialState         &trial,
                        StressResponse        &response) const = 0;

    /// Bulk modulus κ of U(J) (Table 1).
    virtual double bulk_modulus() const = 0;
    /// Shear modulus μ: scales the PPP stabilization (Eq. 4) and b̄ᵉ.
    virtual double shear_modulus() const = 0;
    /// Does the model dissipate (σ_y ξ̇ > 0 possible)?
    virtual bool is_plastic() const { return false; }

    /**
     * Plastic power σ_y ξ̇ [W/m³] of a committed state re-evaluated at the
     * temperature θ (same ξ, ξ̇), and its derivative in θ: the heat source
     * of Eq. 5 at the end-of-step temperature (Thermal/Heat source
     * temperature). Default: the state's own σ_y ξ̇, independent of θ.
     */
    virtual double plastic_power_at(const MaterialState &state, double temperature, double &d_temperature) const
    {
      (void)temperature;
      d_temperature = 0.0;
      return state.plastic_power();
    }

    /**
     * The history the remeshing transfer carries for this model, as named
     * fields with the bounds each must keep (StateLayout). Default:
     * StateLayout::standard(), the members of MaterialState. A model with
     * history of its own returns StateLayout::standard().with({...}) (a
     * static object: the transfer keeps a reference during a call) and
     * overrides pack_state and unpack_state to match.
     */
    virtual const StateLayout &state_layout() const { return StateLayout::standard(); }

    /// Writes the state_layout().n_values() values of `state`, in layout order.
    virtual void pack_state(const MaterialState &state, double *values) const;

    /// Sets `state` from values in layout order, as the transfer has bounded
    /// them (derived values such as plastic_power are not read back).
    virtual void unpack_state(const double *values, MaterialState &state) const;

    /// Deviatoric Kirchhoff stress s of a committed state, from the model's
    /// own stored response (the output's von Mises stress is √(3/2)|s|/J).
    /// No default: an output computed from another model's formula would be
    /// silently wrong.
    virtual SymmetricTensor<2, 3> deviatoric_stress(const MaterialState &state) const = 0;
  };

  /**
   * Registry of constitutive models (a PluginRegistry): each model registers
   * its name, a description, a static declare_parameters and a factory. Its
   * parameters live in "Constitutive model/<name>".
   */
  class ConstitutiveModelFactory
  {
  public:
    using Registry = PluginRegistry<ConstitutiveModel>;

    /// Registers a model; `create` makes it with default values, and the
    /// registry then lets it parse its subsection.
    static bool register_model(const std::string                                  &name,
                               const std::string                                  &description,
                               Registry::Declare                                   declare,
                               std::function<std::unique_ptr<ConstitutiveModel>()> create);

    /// Declares "Constitutive model/Model name" and every model's subsection.
    static void declare_parameters(ParameterHandler &prm);

    /// Creates the model named in "Constitutive model/Model name" and parses
    /// its subsection. Throws with the parameter name on an unknown name.
    static std::unique_ptr<ConstitutiveModel> create(ParameterHandler &prm);

    static std::string names_pattern() { return Registry::names_pattern(); }
  };

  extern template class PluginRegistry<ConstitutiveModel>;
} // namespace pfem_cut

/// Registers CLASS under NAME. CLASS needs a static
/// declare_parameters(ParameterHandler&) and a default constructor.
#define PFEM_CUT_REGISTER_CONSTITUTIVE_MODEL(CLASS, NAME, DESCRIPTION)       \
  namespace                                                                  \
  {                                                                          \
    const bool pfem_cut_registered_##CLASS =                                 \
      ::pfem_cut::ConstitutiveModelFactory::register_model(                  \
        NAME,                                                                \
        DESCRIPTION,                                                         \
        &CLASS::declare_parameters,                                          \
        []() -> std::unique_ptr<::pfem_cut::ConstitutiveModel> {             \
          return std::make_unique<CLASS>();                                  \
        });                                                                  \
  }
