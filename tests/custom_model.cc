// Extending pfem_cut with a constitutive model: the model below is defined
// and registered in this file only (one class + one macro line), chosen by
// name through --set, and runs the plane-strain uniaxial scene. The result
// must equal the same model integrated at one point (1e-8 relative), and
// the model's own parameter subsection must be parsed and checked, and the
// von Mises stress from the model's deviatoric stress must be σ0 at the end.
//
// The worked example of doc/adding_a_constitutive_model.md.
#include <pfem_cut/constitutive/constitutive_model.h>
#include <pfem_cut/constitutive/j2_plasticity.h>
#include <pfem_cut/base/input_error.h>

#include <deal.II/base/mpi.h>

#include "one_point.h"
#include "scene_runner.h"

#include <iostream>

namespace my_models
{
  using namespace pfem_cut;

  /// Perfectly plastic J2 with a yield stress σ_y = σ0 and elastic
  /// constants given as (κ, μ) instead of (E, ν).
  class KappaMuPerfectPlasticity : public ConstitutiveModel
  {
  public:
    static void
    declare_parameters(ParameterHandler &prm)
    {
      prm.declare_entry("Bulk modulus", "175e9", Patterns::Double(), "κ [Pa]");
      prm.declare_entry("Shear modulus", "80e9", Patterns::Double(), "μ [Pa]");
      prm.declare_entry("Yield stress", "500e6", Patterns::Double(), "σ0 [Pa]");
    }

    void
    parse_parameters(ParameterHandler &prm) override
    {
      const double kappa = prm.get_double("Bulk modulus"), mu = prm.get_double("Shear modulus");
      require_input(kappa > 0, "Constitutive model/kappa-mu perfect plasticity/Bulk modulus", "must be > 0");
      require_input(mu > 0, "Constitutive model/kappa-mu perfect plasticity/Shear modulus", "must be > 0");
      // Reuse the library's J2 return mapping with a flat hardening law.
      ElasticConstants e;
      e.E  = 9 * kappa * mu / (3 * kappa + mu);
      e.nu = (3 * kappa - 2 * mu) / (2 * (3 * kappa + mu));
      j2   = std::make_unique<J2Plasticity>(e, std::make_unique<LinearHardening>(prm.get_double("Yield stress"), 0.0));
    }

    void
    update(const StrainIncrement &inc, const MaterialState &committed, MaterialState &trial,
           StressResponse &response) const override
    {
      j2->update(inc, committed, trial, response);
    }
    double bulk_modulus() const override { return j2->bulk_modulus(); }
    double shear_modulus() const override { return j2->shear_modulus(); }
    SymmetricTensor<2, 3> deviatoric_stress(const MaterialState &state) const override
    {
      return j2->deviatoric_stress(state);
    }
    bool   is_plastic() const override { return true; }

  private:
    std::unique_ptr<J2Plasticity> j2;
  };

  PFEM_CUT_REGISTER_CONSTITUTIVE_MODEL(KappaMuPerfectPlasticity, "kappa-mu perfect plasticity",
                                       "J2 perfect plasticity with (κ, μ) elastic constants")
} // namespace my_models

int
main(int argc, char **argv)
{
  using namespace pfem_cut;
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  const std::string scene = "prm/validation/uniaxial_2d.prm";
  const std::vector<std::string> use = {"Constitutive model/Model name=kappa-mu perfect plasticity",
                                        "Constitutive model/kappa-mu perfect plasticity/Yield stress=400e6",
                                        "Time/Number of steps=30"};
  if (testing::run_scene(scene, "custom_model", use) != 0)
    {
      std::cout << "FAIL: the scene with the custom model did not run" << std::endl;
      return 1;
    }
  const testing::Table stats = testing::read_csv("custom_model/statistics.csv");
  const auto           time = stats.column("time"), ry = stats.column("reaction_3_y"),
             ux = stats.column("validation_value");

  my_models::KappaMuPerfectPlasticity model;
  {
    ParameterHandler prm;
    my_models::KappaMuPerfectPlasticity::declare_parameters(prm);
    prm.set("Yield stress", "400e6");
    model.parse_parameters(prm);
  }
  testing::OnePoint point{model, 2};
  const double      dt = 6.3212055883e-6, L = 1e-3, thickness = 1e-3;
  double            worst = 0;
  for (unsigned int i = 0; i < time.size(); ++i)
    {
      const auto [sigma, lat] = point.step(1 - time[i] / L, dt);
      const double sigma_fe   = ry[i] / (thickness * (L + ux[i]));
      worst                   = std::max(worst, std::abs(sigma_fe - sigma) / std::abs(sigma));
    }
  // Plane-strain perfectly plastic limit: |σ_yy − σ_xx| → 2/√3 σ0 (σ_xx = 0).
  const double limit = 2.0 / std::sqrt(3.0) * 400e6;
  const double final = std::abs(ry.back() / (thickness * (L + ux.back())));
  bool         ok    = worst < 1e-8 && time.size() == 30 && std::abs(final - limit) / limit < 0.02;
  std::cout << (ok ? "PASS" : "FAIL") << ": custom model, " << time.size()
            << " steps, max relative stress error vs one point " << worst << " (tolerance 1e-8); final |σ| "
            << final << " vs plane-strain limit 2/√3 σ0 = " << limit << " (2%)" << std::endl;

  // The model's stress output (ConstitutiveModel::deviatoric_stress, the
  // default s = μ dev b̄ᵉ here): on the yield surface of perfect plasticity
  // the Kirchhoff von Mises stress √(3/2)|s| is σ0.
  const double von_mises = std::sqrt(1.5) * model.deviatoric_stress(point.state).norm();
  const bool   vm_ok     = point.state.xi > 0 && std::abs(von_mises - 400e6) / 400e6 < 1e-12;
  std::cout << (vm_ok ? "PASS" : "FAIL") << ": von Mises of the model's deviatoric stress " << von_mises
            << " Pa = σ0 on the yield surface (1e-12)" << std::endl;
  ok = ok && vm_ok;

  // Its parameters are checked like the built-in ones: exit code 2.
  const int rc = testing::run_scene(scene, "custom_model_bad",
                                    {"Constitutive model/Model name=kappa-mu perfect plasticity",
                                     "Constitutive model/kappa-mu perfect plasticity/Shear modulus=-1"});
  std::cout << (rc == 2 ? "PASS" : "FAIL") << ": negative shear modulus rejected with exit code " << rc << std::endl;
  return ok && rc == 2 ? 0 : 1;
}
