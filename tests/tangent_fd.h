// The finite-difference check of a constitutive tangent, shared by the
// constitutive tests: with the committed state fixed, perturb
// f_ε = (1 ± εG) f. The Lie derivative of s gives
//   δs = c_dev : sym(G) + G s + s Gᵀ   (l = δf f⁻¹ = G),
// which is compared with the central difference (s(f_+) − s(f_−)) / 2ε.
#pragma once

#include <pfem_cut/constitutive/constitutive_model.h>

namespace test_checks
{
  using namespace dealii;

  /// A perturbation δf of f with shear, normal and out-of-plane parts, for
  /// tests that perturb f itself: pass G = δf f⁻¹.
  inline Tensor<2, 3>
  sample_deformation_perturbation()
  {
    Tensor<2, 3> df;
    df[0][1] = 0.3;
    df[1][0] = -0.1;
    df[0][0] = 0.2;
    df[2][2] = -0.05;
    df[1][2] = 0.15;
    return df;
  }

  /// |δs_FD − δs| / |δs| of `model` at (increment, committed) along G;
  /// `response` is the update's response at the increment itself.
  inline double
  tangent_fd_error(const pfem_cut::ConstitutiveModel &model,
                   const pfem_cut::StrainIncrement   &increment,
                   const pfem_cut::MaterialState     &committed,
                   const pfem_cut::StressResponse    &response,
                   const Tensor<2, 3>                &G,
                   double                             eps = 1e-7)
  {
    pfem_cut::StrainIncrement ip = increment, im = increment;
    ip.f = (unit_symmetric_tensor<3>() + eps * G) * increment.f;
    im.f = (unit_symmetric_tensor<3>() - eps * G) * increment.f;
    pfem_cut::MaterialState  tp, tm;
    pfem_cut::StressResponse rp, rm;
    model.update(ip, committed, tp, rp);
    model.update(im, committed, tm, rm);
    const SymmetricTensor<2, 3> fd = (rp.tau_dev - rm.tau_dev) / (2 * eps);
    const Tensor<2, 3>          s  = response.tau_dev;
    const SymmetricTensor<2, 3> analytic =
      response.c_dev * symmetrize(G) + symmetrize(G * s + s * transpose(G));
    return (fd - analytic).norm() / analytic.norm();
  }
} // namespace test_checks
