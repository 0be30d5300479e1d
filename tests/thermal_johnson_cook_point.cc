// Johnson–Cook at one integration point (Table 1 (iii), constants of Table 4):
//  1. JohnsonCookHardening::flow_stress(ξ, ξ̇, θ) equals
//       (A + B ξⁿ)(1 + C ln(max(ξ̇/ξ̇_ref, 1)))(1 − clamp((θ−T0)/(Tmelt−T0), 0, 1)ᵐ)
//     to 1e-10 relative, including ξ̇ < ξ̇_ref (rate floor), θ ≥ Tmelt (zero
//     flow stress) and θ < T0 (no hardening by cold);
//  2. its partial derivatives ∂σ_y/∂ξ and ∂σ_y/∂ξ̇ agree with central finite
//     differences (1e-6 relative);
//  3. J2Plasticity::update at temperature θ returns a stress on the softened
//     yield surface ‖s‖ = √⅔ σ_y(ξ_{n+1}, Δξ/Δt, θ) (1e-10 relative), with
//     ξ̇ = Δξ/Δt and yield_stress stored for Eq. 5; at θ ≥ Tmelt s = 0;
//  4. the consistent tangent (Table 3 with the rate term in β0) predicts the
//     stress change of a perturbed deformation (finite differences).
#include <deal.II/base/mpi.h>

#include <pfem_cut/constitutive/hardening_law.h>
#include <pfem_cut/constitutive/j2_plasticity.h>

#include "tangent_fd.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>

using namespace pfem_cut;

namespace
{
  int failures = 0;

  void
  check(bool ok, const char *what, double value, double reference, double error, double tol)
  {
    std::printf("%-58s value % .12e  ref % .12e  err %.2e  tol %.1e  %s\n", what, value, reference, error, tol,
                ok ? "ok" : "FAIL");
    if (!ok)
      ++failures;
  }

  double
  rel_err(double a, double b, double scale)
  {
    return std::abs(a - b) / std::max(std::abs(b), scale);
  }

  // The formula of Table 1 (iii), written out independently of the code.
  double
  jc_formula(const JohnsonCookHardening::Constants &c, double xi, double rate, double theta)
  {
    const double strain = c.A + c.B * std::pow(xi, c.n);
    const double r      = rate > c.reference_rate ? 1.0 + c.C * std::log(rate / c.reference_rate) : 1.0;
    double       ts     = (theta - c.T0) / (c.Tmelt - c.T0);
    ts                  = ts < 0 ? 0 : (ts > 1 ? 1 : ts);
    return strain * r * (1.0 - std::pow(ts, c.m));
  }

  Tensor<2, 3>
  shear_f(double g, double stretch)
  {
    Tensor<2, 3> f = unit_symmetric_tensor<3>();
    f[0][1]        = g;
    f[0][0]        = stretch;
    f[1][1]        = 1.0 / stretch;
    return f;
  }
} // namespace

int
main(int argc, char **argv)
{
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);

  const JohnsonCookHardening::Constants table4{860e6, 683e6, 0.47, 0.035, 1.0, 1.0, 293.15, 1793.0};
  JohnsonCookHardening::Constants       m_half = table4;
  m_half.m                                     = 0.5;
  m_half.reference_rate                        = 10.0;

  struct Case
  {
    const char *name;
    double      xi, rate, theta;
  };
  const Case cases[] = {
    {"room temperature, rate 1e4/s", 0.3, 1e4, 293.15},
    {"hot (800 K), rate 1.8e4/s (Sec. 5.1)", 1.2, 1.8e4, 800.0},
    {"rate below reference (floor: factor 1)", 0.05, 0.5, 500.0},
    {"zero rate (floor)", 0.5, 0.0, 400.0},
    {"exactly at reference rate", 0.5, 1.0, 400.0},
    {"below T0 (clamp: no cold hardening)", 0.2, 100.0, 250.0},
    {"at Tmelt (clamp: zero)", 0.3, 1e3, 1793.0},
    {"above Tmelt (clamp: zero)", 0.3, 1e3, 2500.0},
    {"xi = 0 (initial yield)", 0.0, 1e3, 600.0},
  };

  std::printf("== 1. flow stress vs the Johnson-Cook formula (rel. tol 1e-10)\n");
  for (const JohnsonCookHardening::Constants *c : {&table4, static_cast<const JohnsonCookHardening::Constants *>(&m_half)})
    {
      const JohnsonCookHardening jc(*c);
      for (const Case &k : cases)
        {
          const double value = jc.flow_stress(k.xi, k.rate, k.theta).value;
          const double ref   = jc_formula(*c, k.xi, k.rate, k.theta);
          // Zero reference (melt): measure against A.
          const double err = rel_err(value, ref, ref == 0 ? c->A : 0.0);
          char         what[128];
          std::snprintf(what, sizeof what, "m=%g: %s", c->m, k.name);
          check(err <= 1e-10, what, value, ref, err, 1e-10);
        }
    }
  {
    // Sanity of the physics, not just of the transcription: heating softens
    // by exactly (1 − θ*) for m = 1, rate 1e4 hardens by 1 + C ln 1e4.
    const JohnsonCookHardening jc(table4);
    const double s0 = jc.flow_stress(0.3, 1.0, 293.15).value;
    const double s1 = jc.flow_stress(0.3, 1.0, 1043.075).value; // θ* = 0.5
    check(std::abs(s1 / s0 - 0.5) < 1e-12, "softening ratio at theta* = 0.5", s1 / s0, 0.5,
          std::abs(s1 / s0 - 0.5), 1e-12);
    const double s2 = jc.flow_stress(0.3, 1e4, 293.15).value;
    const double r  = 1.0 + 0.035 * std::log(1e4);
    check(std::abs(s2 / s0 - r) < 1e-12, "rate factor at 1e4/s", s2 / s0, r, std::abs(s2 / s0 - r), 1e-12);
  }

  std::printf("== 2. partial derivatives vs central differences (rel. tol 1e-6)\n");
  for (const JohnsonCookHardening::Constants *c : {&table4, static_cast<const JohnsonCookHardening::Constants *>(&m_half)})
    {
      const JohnsonCookHardening jc(*c);
      for (const Case &k : cases)
        {
          if (k.xi == 0.0 || k.rate == c->reference_rate || k.rate == 0.0)
            continue; // kinks: one-sided derivatives, checked below
          const FlowStress y  = jc.flow_stress(k.xi, k.rate, k.theta);
          const double     hx = 1e-6 * k.xi, hr = 1e-6 * k.rate;
          const double     fd_xi =
            (jc.flow_stress(k.xi + hx, k.rate, k.theta).value - jc.flow_stress(k.xi - hx, k.rate, k.theta).value) /
            (2 * hx);
          const double fd_rate =
            (jc.flow_stress(k.xi, k.rate + hr, k.theta).value - jc.flow_stress(k.xi, k.rate - hr, k.theta).value) /
            (2 * hr);
          char what[128];
          std::snprintf(what, sizeof what, "m=%g d/dxi   %s", c->m, k.name);
          double e = rel_err(y.d_xi, fd_xi, 1e-6 * c->B);
          check(e <= 1e-6, what, y.d_xi, fd_xi, e, 1e-6);
          std::snprintf(what, sizeof what, "m=%g d/drate %s", c->m, k.name);
          e = rel_err(y.d_xi_rate, fd_rate, 1e-6 * c->A * c->C / std::max(k.rate, 1.0));
          check(e <= 1e-6, what, y.d_xi_rate, fd_rate, e, 1e-6);
        }
      // Below the reference rate the floor makes σ_y rate independent.
      const FlowStress y = jc.flow_stress(0.2, 0.5 * c->reference_rate, 400);
      check(y.d_xi_rate == 0.0, "d/drate = 0 below reference rate", y.d_xi_rate, 0.0, std::abs(y.d_xi_rate), 0.0);
    }

  std::printf("== 3. J2 return mapping lands on the softened yield surface\n");
  ElasticConstants e;
  e.E  = 210e9;
  e.nu = 0.3;
  const J2Plasticity j2(e, std::make_unique<JohnsonCookHardening>(table4));
  const double       sqrt23 = std::sqrt(2.0 / 3.0);
  const double       dt     = 1e-5;
  MaterialState      committed;
  committed.xi = 0.1;
  for (const double theta : {293.15, 700.0, 1200.0, 1793.0, 1900.0})
    {
      StrainIncrement inc;
      inc.f           = shear_f(0.02, 1.003);
      inc.dt          = dt;
      inc.temperature = theta;
      MaterialState  trial;
      StressResponse resp;
      j2.update(inc, committed, trial, resp);
      const double norm_s = resp.tau_dev.norm();
      const double rate   = (trial.xi - committed.xi) / dt;
      const double sy     = jc_formula(table4, trial.xi, rate, theta);
      char         what[128];
      std::snprintf(what, sizeof what, "theta=%6.1f K: |s| vs sqrt(2/3) sigma_y(xi,rate,theta)", theta);
      const double ref = sqrt23 * sy;
      const double err = rel_err(norm_s, ref, ref == 0 ? table4.A : 0.0);
      check(err <= 1e-10 && trial.xi > committed.xi, what, norm_s, ref, err, 1e-10);
      std::snprintf(what, sizeof what, "theta=%6.1f K: xi_rate = dxi/dt", theta);
      check(std::abs(trial.xi_rate - rate) <= 1e-12 * rate, what, trial.xi_rate, rate,
            std::abs(trial.xi_rate - rate) / rate, 1e-12);
      std::snprintf(what, sizeof what, "theta=%6.1f K: stored yield stress (for Eq. 5)", theta);
      const double e2 = rel_err(trial.yield_stress, sy, sy == 0 ? table4.A : 0.0);
      check(e2 <= 1e-10, what, trial.yield_stress, sy, e2, 1e-10);
      std::printf("   theta=%.1f: xi_{n+1} = %.6e, rate = %.6e 1/s, sigma_y = %.6e Pa\n", theta, trial.xi, rate, sy);
    }

  std::printf("== 4. consistent tangent (rate term in beta0) vs finite differences\n");
  {
    // δs = c_dev : d + l s + s lᵀ for f → f + ε δf, l = δf f⁻¹, d = sym(l)
    // (the Oldroyd rate of s, as MixedMechanics uses c_dev).
    for (const double theta : {293.15, 900.0})
      {
        StrainIncrement inc;
        inc.f           = shear_f(0.02, 1.003);
        inc.dt          = dt;
        inc.temperature = theta;
        MaterialState  trial;
        StressResponse resp;
        j2.update(inc, committed, trial, resp);
        const Tensor<2, 3> df = test_checks::sample_deformation_perturbation();
        const double err = test_checks::tangent_fd_error(j2, inc, committed, resp, df * invert(inc.f));
        char         what[128];
        std::snprintf(what, sizeof what, "theta=%6.1f K: |ds_fd - ds| / |ds|", theta);
        check(err <= 1e-5, what, err, 0.0, err, 1e-5);
      }
  }

  std::printf("%s: %d failure(s)\n", failures ? "FAILED" : "PASSED", failures);
  return failures ? 1 : 0;
}
