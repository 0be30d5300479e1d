// One material point driven through homogeneous uniaxial loading: the
// reference for the homogeneous validation scenes.
#pragma once

#include <pfem_cut/constitutive/constitutive_model.h>

#include <cmath>
#include <utility>

namespace pfem_cut::testing
{
  /// One material point: stretch λ_axial(t) prescribed (axis 1), lateral
  /// stretches (axis 0, and 2 in 3D) from τ_00 = 0 by Newton with a
  /// finite-difference slope; plane strain keeps λ_2 = 1.
  struct OnePoint
  {
    const ConstitutiveModel &model;
    unsigned int             dim;
    MaterialState            state = MaterialState();
    double                   lat = 1, ax = 1;

    /// Returns (axial Cauchy stress, lateral stretch) after the step.
    std::pair<double, double>
    step(double new_ax, double dt)
    {
      auto residual = [&](double new_lat, MaterialState &trial, StressResponse &r) {
        StrainIncrement inc;
        inc.dt = dt;
        inc.f  = unit_symmetric_tensor<3>();
        inc.f[0][0] = new_lat / lat;
        inc.f[1][1] = new_ax / ax;
        if (dim == 3)
          inc.f[2][2] = new_lat / lat;
        model.update(inc, state, trial, r);
        const double p = model.bulk_modulus() * std::log(trial.J);
        return p + r.tau_dev[0][0];
      };
      double         x = lat, h = 1e-7;
      MaterialState  trial;
      StressResponse r;
      for (unsigned int it = 0; it < 50; ++it)
        {
          const double g  = residual(x, trial, r);
          MaterialState  t2;
          StressResponse r2;
          const double dg = (residual(x * (1 + h), t2, r2) - residual(x * (1 - h), t2, r2)) / (2 * h * x);
          const double dx = -g / dg;
          x += dx;
          if (std::abs(dx) < 1e-15 * x)
            break;
        }
      residual(x, trial, r);
      state = trial;
      lat   = x;
      ax    = new_ax;
      const double p = model.bulk_modulus() * std::log(trial.J);
      return {(p + r.tau_dev[1][1]) / trial.J, lat};
    }
  };

} // namespace pfem_cut::testing
