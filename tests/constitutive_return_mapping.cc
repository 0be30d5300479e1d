// The radial return of J2Plasticity (Table 2, step 4) over a grid of states,
// for every hardening law: Johnson–Cook (Table 4, and m = 1/2 with a higher
// reference rate), linear (perfect and hardening) and saturation.
// Grid: committed ξ_n = 0 (virgin), 1e-8, 1e-3, 0.1, 1.5; θ = 293.15, 900,
// 1500 K; Δt = 1.33e-6 s (cut2d) and 1e-3 s; simple shears from just below
// the yield point to 50 times the yield strain.
//  1. A plastic trial state (‖s_tr‖ > √⅔ σ_y(ξ_n, 0, θ)) returns onto the
//     yield surface ‖s‖ = √⅔ σ_y(ξ_{n+1}, (ξ_{n+1} − ξ_n)/Δt, θ) to 1e-13 of
//     ‖s_tr‖ (1e-12 of σ_y for the named virgin case below), with ξ_{n+1} > ξ_n, and ‖s‖ ≤ ‖s_tr‖.
//  2. An elastic trial state keeps ξ_n, ξ̇ = 0 and s = s_tr.
//  3. The consistent tangent (Table 3) at virgin points (ξ_n = 0, where
//     ∂(Bξⁿ)/∂ξ is unbounded for n < 1) predicts the stress change of a
//     perturbed deformation (central differences, 1e-5).
// Case 1 at ξ_n = 0 with Johnson–Cook failed before the return mapping was
// rewritten: a Newton step that was short because the slope is unbounded
// counted as converged, and the stress stayed at the trial value.
#include <deal.II/base/mpi.h>

#include <pfem_cut/constitutive/hardening_law.h>
#include <pfem_cut/constitutive/j2_plasticity.h>

#include "tangent_fd.h"
#include "test_checks.h"

#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

using namespace pfem_cut;
using test_checks::check;

namespace
{
  Tensor<2, 3>
  shear_f(double g)
  {
    Tensor<2, 3> f = unit_symmetric_tensor<3>();
    f[0][1]        = g;
    f[2][2]        = 1.0 + 0.1 * g; // a little out-of-plane stretch: all of s
    return f;
  }

  struct Law
  {
    std::string                   name;
    std::unique_ptr<HardeningLaw> (*make)();
  };
} // namespace

int
main(int argc, char **argv)
{
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);

  const std::vector<Law> laws = {
    {"Johnson-Cook (Table 4)",
     [] {
       return std::unique_ptr<HardeningLaw>(std::make_unique<JohnsonCookHardening>(
         JohnsonCookHardening::Constants{860e6, 683e6, 0.47, 0.035, 1.0, 1.0, 293.15, 1793.0}));
     }},
    {"Johnson-Cook m=0.5, rate_ref=10",
     [] {
       return std::unique_ptr<HardeningLaw>(std::make_unique<JohnsonCookHardening>(
         JohnsonCookHardening::Constants{860e6, 683e6, 0.47, 0.035, 10.0, 0.5, 293.15, 1793.0}));
     }},
    {"perfect plasticity",
     [] { return std::unique_ptr<HardeningLaw>(std::make_unique<LinearHardening>(860e6, 0.0)); }},
    {"linear hardening",
     [] { return std::unique_ptr<HardeningLaw>(std::make_unique<LinearHardening>(860e6, 2e9)); }},
    {"saturation",
     [] { return std::unique_ptr<HardeningLaw>(std::make_unique<SaturationHardening>(860e6, 1200e6, 1e8, 16.93)); }},
  };
  ElasticConstants elastic;
  elastic.E  = 210e9;
  elastic.nu = 0.3;
  const double sqrt23 = std::sqrt(2.0 / 3.0);

  unsigned int n_plastic = 0, n_elastic = 0, n_memo_hits = 0, n_memo_mismatches = 0;
  double       worst_surface = 0, worst_virgin_tangent = 0;
  for (const Law &law : laws)
    {
      const J2Plasticity  j2(elastic, law.make());
      const HardeningLaw &h = j2.hardening_law();
      // One memo for the whole grid, as one material point would see it:
      // consecutive calls share ξ_n and θ (a hit) until either changes (the
      // key must then invalidate it).
      StaticYieldMemo memo;
      for (const double xi_n : {0.0, 1e-8, 1e-3, 0.1, 1.5})
        for (const double theta : {293.15, 900.0, 1500.0})
          for (const double dt : {1.33e-6, 1e-3})
            for (const double g : {0.004, 0.0063, 0.0065, 0.007, 0.01, 0.03, 0.1, 0.3})
              {
                MaterialState committed;
                committed.xi = xi_n;
                StrainIncrement inc;
                inc.f           = shear_f(g);
                inc.dt          = dt;
                inc.temperature = theta;
                MaterialState  trial;
                StressResponse resp;
                j2.update(inc, committed, trial, resp);
                {
                  // The assembly's fast path: memoized σ_y(ξ_n, 0, θ), the
                  // return started at the memo's γ of the previous call (here
                  // another shear g: a harder start than the previous Newton
                  // iterate of the assembly), and the in-plane tangent only.
                  // Same state, stress and in-plane moduli to round-off of the
                  // return's tolerance (1e-14 ‖s_tr‖).
                  StrainIncrement fast = inc;
                  fast.memo            = &memo;
                  fast.plane_tangent   = true;
                  n_memo_hits += memo.xi == xi_n && memo.temperature == theta;
                  MaterialState  trial_fast;
                  StressResponse resp_fast;
                  j2.update(fast, committed, trial_fast, resp_fast);
                  // The return converges to 1e-14 ‖s_tr‖ (‖s_tr‖ up to 300 σ_y).
                  const double s_scale = ElasticPredictor(inc.f, committed, elastic.mu()).s.norm();
                  double       c_scale = 0, c_diff = 0;
                  for (unsigned int i = 0; i < 2; ++i)
                    for (unsigned int j = 0; j < 2; ++j)
                      for (unsigned int k = 0; k < 2; ++k)
                        for (unsigned int l = 0; l < 2; ++l)
                          {
                            c_scale = std::max(c_scale, std::abs(resp.c_dev[i][j][k][l]));
                            c_diff  = std::max(c_diff, std::abs(resp_fast.c_dev[i][j][k][l] - resp.c_dev[i][j][k][l]));
                          }
                  const bool same = std::abs(trial_fast.xi - trial.xi) <= 1e-10 * (trial.xi - xi_n) + 1e-18 &&
                                    std::abs(trial_fast.yield_stress - trial.yield_stress) <= 1e-12 * trial.yield_stress &&
                                    (trial_fast.be_bar - trial.be_bar).norm() <= 1e-12 &&
                                    (resp_fast.tau_dev - resp.tau_dev).norm() <= 1e-12 * s_scale &&
                                    c_diff <= 1e-8 * c_scale;
                  if (!same)
                    ++n_memo_mismatches;
                }
                const ElasticPredictor pred(inc.f, committed, elastic.mu());
                const double           norm_tr = pred.s.norm();
                const double           y_n     = h.flow_stress(xi_n, 0.0, theta).value;
                char                   where[160];
                std::snprintf(where, sizeof where, "%s xi_n=%g theta=%g dt=%g g=%g", law.name.c_str(), xi_n, theta,
                              dt, g);
                if (norm_tr > sqrt23 * y_n)
                  {
                    ++n_plastic;
                    const double rate = (trial.xi - xi_n) / dt;
                    const double sy   = h.flow_stress(trial.xi, rate, theta).value;
                    // Relative to ‖s_tr‖: the return subtracts 2μ̄γn from s_tr,
                    // so round-off scales with ‖s_tr‖ (up to 300 σ_y here).
                    const double err  = std::abs(resp.tau_dev.norm() - sqrt23 * sy) / norm_tr;
                    worst_surface     = std::max(worst_surface, err);
                    if (err > 1e-13 || !(trial.xi > xi_n) || resp.tau_dev.norm() > norm_tr * (1 + 1e-14))
                      check(false, std::string("plastic, on the yield surface: ") + where, resp.tau_dev.norm(),
                            sqrt23 * sy, 1e-13);
                  }
                else
                  {
                    ++n_elastic;
                    if (trial.xi != xi_n || trial.xi_rate != 0.0 || (resp.tau_dev - pred.s).norm() > 1e-14 * norm_tr)
                      check(false, std::string("elastic, state kept: ") + where, trial.xi, xi_n, 0.0);
                  }

                // 3. Tangent at virgin points, plastic cases.
                if (xi_n == 0.0 && norm_tr > sqrt23 * y_n && dt == 1.33e-6)
                  {
                    const Tensor<2, 3> df = test_checks::sample_deformation_perturbation();
                    const double err =
                      test_checks::tangent_fd_error(j2, inc, committed, resp, df * invert(inc.f), 1e-7 * std::max(g, 0.01));
                    worst_virgin_tangent = std::max(worst_virgin_tangent, err);
                    if (err > 1e-5)
                      check(false, std::string("virgin tangent vs FD: ") + where, err, 0.0, 1e-5);
                  }
              }
    }
  std::printf("%u plastic and %u elastic trial states\n", n_plastic, n_elastic);
  check(n_plastic > 300 && n_elastic > 30, "the grid has plastic and elastic trial states", n_plastic, 300, 0);
  check(worst_surface <= 1e-13, "worst | |s| - sqrt(2/3) sigma_y | / |s_tr| over the plastic states", worst_surface,
        0.0, 1e-13);
  check(worst_virgin_tangent <= 1e-5, "worst tangent error at virgin points (central differences)",
        worst_virgin_tangent, 0.0, 1e-5);
  check(n_memo_mismatches == 0, "memo (yield stress, start gamma) + in-plane tangent = plain update",
        n_memo_mismatches, 0, 0);
  check(n_memo_hits > 500, "... of which memo hits (the others invalidated by a new xi_n or theta)", n_memo_hits,
        500, 0);

  // The regression of the rewrite, named: a virgin Johnson–Cook point 1%
  // over its initial yield stress at the time step of cut2d.
  {
    const J2Plasticity j2(elastic, laws[0].make());
    MaterialState      committed;
    StrainIncrement    inc;
    inc.dt          = 1.33e-6;
    inc.temperature = 524.0;
    // Scale the shear until ‖s_tr‖ = 1.01 √⅔ σ_y(0, 0, θ).
    const double target = 1.01 * sqrt23 * j2.hardening_law().flow_stress(0.0, 0.0, inc.temperature).value;
    double       lo = 0, hi = 0.1;
    for (unsigned int i = 0; i < 100; ++i)
      {
        const double mid = 0.5 * (lo + hi);
        (ElasticPredictor(shear_f(mid), committed, elastic.mu()).s.norm() < target ? lo : hi) = mid;
      }
    inc.f = shear_f(0.5 * (lo + hi));
    MaterialState  trial;
    StressResponse resp;
    j2.update(inc, committed, trial, resp);
    const double sy = j2.hardening_law().flow_stress(trial.xi, trial.xi_rate, inc.temperature).value;
    check(std::abs(resp.tau_dev.norm() - sqrt23 * sy) <= 1e-12 * sy,
          "virgin JC point, 1% over yield: |s| = sqrt(2/3) sigma_y(xi, rate, theta)", resp.tau_dev.norm(),
          sqrt23 * sy, 1e-12);
    check(trial.xi > 1e-7, "virgin JC point, 1% over yield: plastic strain > 1e-7 (not round-off)", trial.xi,
          1e-7, 0);
  }
  return test_checks::finish();
}
