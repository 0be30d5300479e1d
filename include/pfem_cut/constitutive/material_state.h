#pragma once

#include <deal.II/base/symmetric_tensor.h>

namespace pfem_cut
{
  using namespace dealii;

  /**
   * The history of one material point: everything the return mapping needs
   * from the last converged step, and everything PFEM must carry between
   * meshes (Section 3, point 2), as the model's state layout names it
   * (ConstitutiveModel::state_layout). Tensors are always 3x3; in plane strain the
   * out-of-plane components are carried too.
   */
  struct MaterialState
  {
    /// Isochoric elastic left Cauchy-Green tensor b̄ᵉ (Table 1), det = 1.
    SymmetricTensor<2, 3> be_bar = unit_symmetric_tensor<3>();
    /// Total Jacobian J = det F, needed by ln J in the volumetric equation.
    double J = 1.0;
    /// Equivalent plastic strain ξ.
    double xi = 0.0;
    /// Equivalent plastic strain rate ξ̇ = Δξ/Δt.
    double xi_rate = 0.0;
    /// Yield stress σ_y at the end of the step (for D = χ σ_y ξ̇, Eq. 5).
    double yield_stress = 0.0;

    /// Room for the history of a model beyond the members above: up to
    /// n_history scalars, which the model names in its state layout and
    /// packs and unpacks itself (ConstitutiveModel::state_layout). A fixed
    /// array, so that states are copied in the hot loops without any
    /// allocation; the built-in models use none of it.
    static constexpr unsigned int n_history = 4;
    double                        history[n_history] = {};

    /// Plastic power per unit volume, σ_y ξ̇ (the refinement indicator of
    /// Section 3.2 and, times χ, the heat source of Eq. 5).
    double plastic_power() const { return yield_stress * xi_rate; }
  };

  /**
   * What a model may memoize per material point between the assemblies of
   * one step: the static flow stress σ_y(ξ_n, 0, θ) of the start of the
   * step, which J2 plasticity needs at every update (elastic check, Table 2
   * step 3) and which changes only when ξ_n or θ do, and the plastic
   * multiplier γ of the last return at this point, where the return mapping
   * of the next Newton iterate starts. Both are keyed on the values they
   * were computed from, so that a new committed state (commit, remeshing
   * transfer) or temperature (staggered heat step) invalidates them without
   * anyone having to say so. Not part of the history: never transferred,
   * never committed.
   */
  struct StaticYieldMemo
  {
    double xi          = -1.0; ///< ξ_n it was computed for (ξ ≥ 0: none yet)
    double temperature = -1.0; ///< θ it was computed for
    double value       = 0.0;  ///< σ_y(ξ_n, 0, θ) [Pa]
    double gamma       = 0.0;  ///< γ of the last plastic return (0: none)
  };

  /**
   * What a stress update returns besides the trial state: the deviatoric
   * Kirchhoff stress s and its spatial tangent c_dev (Table 3). The volumetric
   * part p·1 is added by the mixed formulation, where p is a field.
   */
  struct StressResponse
  {
    SymmetricTensor<2, 3> tau_dev;
    SymmetricTensor<4, 3> c_dev;
  };
} // namespace pfem_cut
