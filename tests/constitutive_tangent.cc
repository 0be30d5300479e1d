// The consistent tangent (Table 3, and the elastic c_dev,trial) equals a
// central finite-difference derivative of the stress update, to 1e-6
// relative, in the elastic and the plastic regime, for every hardening law.
//
// With the committed state fixed, perturb f_ε = (1 + εG) f. The Lie
// derivative gives δs = c_dev : sym(G) + G s + s Gᵀ (l = δf f⁻¹ = G).
#include <pfem_cut/constitutive/j2_plasticity.h>

#include "tangent_fd.h"

#include <cmath>
#include <iostream>
#include <memory>

using namespace pfem_cut;

namespace
{
  int failures = 0;

  Tensor<2, 3>
  matrix(double a, double b, double c, double d, double e, double f, double g, double h, double i)
  {
    Tensor<2, 3> t;
    t[0][0] = a, t[0][1] = b, t[0][2] = c, t[1][0] = d, t[1][1] = e, t[1][2] = f, t[2][0] = g,
    t[2][1] = h, t[2][2] = i;
    return t;
  }

  /// Returns the relative error |FD − analytic| / |analytic| for one state.
  double
  check(const ConstitutiveModel &model, const MaterialState &committed, const Tensor<2, 3> &f,
        double dt, double temperature, bool expect_plastic, const std::string &label)
  {
    StrainIncrement inc{f, dt, temperature};
    MaterialState   trial;
    StressResponse  r0;
    model.update(inc, committed, trial, r0);
    const bool plastic = trial.xi > committed.xi;

    const Tensor<2, 3> G[2] = {matrix(0.3, -0.2, 0.1, 0.5, -0.1, 0.2, -0.4, 0.3, 0.25),
                               matrix(-0.1, 0.7, 0.0, 0.2, 0.4, -0.3, 0.1, 0.0, -0.6)};
    double             worst = 0;
    for (const auto &g : G)
      worst = std::max(worst, test_checks::tangent_fd_error(model, inc, committed, r0, g));
    const bool ok = worst < 1e-6 && plastic == expect_plastic;
    std::cout << (ok ? "PASS " : "FAIL ") << label << ": " << (plastic ? "plastic" : "elastic")
              << ", relative FD error " << worst << " (tolerance 1e-6)" << std::endl;
    failures += !ok;
    return worst;
  }
} // namespace

int
main()
{
  ElasticConstants e;
  e.E  = 210e9;
  e.nu = 0.3;

  // A committed state with a non-trivial elastic strain and plastic history.
  MaterialState committed;
  {
    Tensor<2, 3> b = matrix(1.002, 0.001, 0.0005, 0.001, 0.999, -0.0003, 0.0005, -0.0003, 1.0);
    SymmetricTensor<2, 3> bs = symmetrize(b * transpose(b));
    committed.be_bar = bs / std::cbrt(determinant(bs));
    committed.xi     = 0.3;
    committed.J      = 0.999;
  }
  const Tensor<2, 3> small = matrix(1.0002, 0.0001, 0, -0.0001, 0.9999, 0.00005, 0, 0, 1.0);
  const Tensor<2, 3> large = matrix(1.01, 0.02, 0.003, -0.005, 0.985, 0.002, 0.001, 0.0, 1.002);

  NeoHooke nh;
  nh.elastic = e;
  check(nh, committed, large, 1e-6, 293.15, false, "neo-hooke");

  std::vector<std::pair<std::string, std::shared_ptr<J2Plasticity>>> models;
  models.emplace_back("J2 linear", std::make_shared<J2Plasticity>(e, std::make_unique<LinearHardening>(4e8, 2e9)));
  models.emplace_back("J2 saturation",
                      std::make_shared<J2Plasticity>(e, std::make_unique<SaturationHardening>(4e8, 8e8, 1e8, 16.93)));
  JohnsonCookHardening::Constants jc{860e6, 683e6, 0.47, 0.035, 1.0, 1.0, 293.15, 1793.0};
  models.emplace_back("J2 Johnson-Cook", std::make_shared<J2Plasticity>(e, std::make_unique<JohnsonCookHardening>(jc)));

  MaterialState virgin;
  for (const auto &[name, model] : models)
    {
      // Elastic: a virgin point and a tiny increment; plastic: a large one,
      // from a virgin point (ξ_n = 0) and from a hardened one.
      check(*model, virgin, small, 1e-6, 293.15, false, name + ", elastic");
      check(*model, virgin, large, 1e-6, 293.15, true, name + ", plastic from virgin");
      check(*model, committed, large, 1e-6, 500.0, true, name + ", plastic, hardened, 500 K");
    }
  std::cout << (failures ? "FAILED" : "all passed") << std::endl;
  return failures ? 1 : 0;
}
