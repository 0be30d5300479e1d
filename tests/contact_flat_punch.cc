// A flat rigid tool (the flat flank face of a tool with rake = clearance = 0)
// pressing an elastic Neo-Hooke block through MixedMechanics:
//  1. Plane-strain compression between the frictionless tool and a
//     frictionless support, lateral faces free (x = 0 a symmetry plane):
//     F = E/(1−ν²) · (δ − ḡ)/H · L per unit thickness, ḡ the mean penetration.
//     The contact force must match within 1 %, and the penetration must
//     follow the springs-in-series prediction ḡ = δ k_b/(k_b + k_p),
//     k_b = E'L/H, k_p = ε_N ΣA, i.e. shrink ∝ 1/ε_N.
//  2. The same in 3D (z faces fixed in z: plane strain), F = E' ε L W.
//  3. Sliding with friction: the pressed tool moves along x over a clamped
//     block; |F_T|/|F_N| = μ within 1 %.
#include <deal.II/base/mpi.h>

#include <pfem_cut/constitutive/j2_plasticity.h>
#include <pfem_cut/contact/penalty_contact.h>
#include <pfem_cut/geometry/initial_geometry.h>
#include <pfem_cut/geometry/simplex_mesh.h>
#include <pfem_cut/mechanics/mixed_mechanics.h>

#include <cmath>
#include <cstdio>

#include "test_checks.h"

using namespace pfem_cut;

namespace
{
  using test_checks::check;
  using test_checks::failures;
  const double E = 210e9, nu = 0.3, Ep = E / (1 - nu * nu);
  const double L = 2e-3, H = 1e-3, W = 1e-3;

  void
  check_rel(const std::string &what, double value, double reference, double rel)
  {
    check(std::abs(value - reference) <= rel * std::abs(reference), what + " (rel)", value, reference, rel);
  }

  struct Result
  {
    ContactRecord<3> record; // padded to 3 components
    double           sum_active_measure = 0;
    double           mean_penetration   = 0;
    bool             converged          = true;
    unsigned int     newton             = 0;
  };

  /// Runs `n_steps` of the block [0,L]×[0,H](×[0,W]) under the tool; the
  /// tool moves with its own velocity from its initial position.
  template <int dim>
  Result
  run_block(const std::vector<unsigned int> &subdivisions, const ToolParameters &tp, const ContactParameters &cp,
            const MechanicalBoundaryConditions<dim> &bc, unsigned int n_steps, double dt,
            std::vector<ContactRecord<dim>> *history = nullptr)
  {
    std::vector<double> upper = {L, H};
    if (dim == 3)
      upper.push_back(W);
    const GeometryParameters geo = GeometryParameters::box(std::vector<double>(dim, 0.0), upper, subdivisions);
    const SimplexMesh<dim> mesh = make_initial_mesh<dim>(geo);
    Triangulation<dim>     tria;
    build_triangulation(mesh, tria);

    NeoHooke model;
    model.elastic.E  = E;
    model.elastic.nu = nu;
    SolverParameters sp;
    sp.residual_tolerance  = 1e-9;
    sp.increment_tolerance = 1e-9;
    MixedMechanics<dim> mech(model, sp);
    mech.setup(tria);

    RigidTool<dim>      tool(tp);
    PenaltyContact<dim> contact(tool, cp);
    Result              res;
    double              t = 0;
    for (unsigned int s = 0; s < n_steps; ++s)
      {
        const NewtonReport rep = mech.solve_step(t, dt, bc, &contact);
        if (!rep.converged)
          {
            for (const double r : rep.residuals)
              std::printf(" %.2e", r);
            std::printf("  step %u failed: %s\n", s + 1, rep.failure.c_str());
            res.converged = false;
            return res;
          }
        res.newton += rep.iterations;
        std::printf("    step %u Newton residuals:", s + 1);
        for (const double r : rep.residuals)
          std::printf(" %.1e", r);
        std::printf("\n");
        // The force MixedMechanics summed must equal the contact's record.
        const Tensor<1, dim> mf = mech.contact_force();
        if ((mf + contact.record().force_on_tool).norm() > 1e-9 * mf.norm())
          {
            std::printf("  MixedMechanics::contact_force() != -record().force_on_tool\n");
            ++failures;
          }
        mech.commit();
        t += dt;
        if (history)
          history->push_back(contact.record());
      }
    const ContactRecord<dim> &r = contact.record();
    for (unsigned int d = 0; d < dim; ++d)
      {
        res.record.force_on_tool[d]            = r.force_on_tool[d];
        res.record.normal_force_on_body[d]     = r.normal_force_on_body[d];
        res.record.tangential_force_on_body[d] = r.tangential_force_on_body[d];
      }
    res.record.max_penetration = r.max_penetration;
    res.record.n_active        = r.n_active;
    double sum_ag = 0;
    for (const auto &p : contact.active_points())
      {
        res.sum_active_measure += p.measure;
        sum_ag += p.measure * (-p.gap);
      }
    res.mean_penetration = sum_ag / res.sum_active_measure;
    return res;
  }

  /// A tool whose flat flank face (y = tip y for x ≥ tip x) covers the top
  /// of the block: rake = clearance = 0, tip far left of the block.
  ToolParameters
  flat_tool(double tip_y, const Tensor<1, 2> &velocity)
  {
    ToolParameters tp;
    tp.rake_angle      = 0;
    tp.clearance_angle = 0;
    tp.edge_radius     = 1e-6;
    tp.tip_position    = Point<2>(-0.5e-3, tip_y);
    tp.velocity        = velocity;
    return tp;
  }
} // namespace

int
main(int argc, char **argv)
{
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);

  const double strain = 1e-3, delta = strain * H; // small strain: finite-strain effects ~1e-3
  const unsigned int nx = 20, ny = 10;
  const double       h  = L / nx;

  // --- 1. 2D compression, penalty study. The tool starts touching the top
  // (φ = 0, inactive) and moves down by δ in two steps.
  {
    MechanicalBoundaryConditions<2> bc;
    bc.fixed[0] = {{true, false}}; // x = 0: symmetry (frictionless)
    bc.fixed[2] = {{false, true}}; // y = 0: frictionless support
    const double dt = 1.0, n_steps = 2;
    const double kb = Ep * L / H;
    std::printf("\nplane-strain compression: L = %g m, H = %g m, mesh %ux%u (h = %g m), E = %g Pa, nu = %g, "
                "delta = %g m\n",
                L, H, nx, ny, h, E, nu, delta);
    std::printf("%12s %10s %14s %14s %12s %12s %12s %10s %8s\n", "eps_N[Pa/m]", "eps*h/E", "F[N/m]", "F_el(d-g)",
                "g_mean[m]", "g_max[m]", "g_series[m]", "g_mean/d", "Newton");
    double previous_g = 0;
    for (const double beta : {1.0, 10.0, 100.0, 1000.0})
      {
        ContactParameters cp;
        cp.penalty = beta * E / h;
        cp.penalty_smoothing = 0; // the plain law p = ε_N g, whose series-spring penetration is checked
        const Result res = run_block<2>({nx, ny}, flat_tool(H, Tensor<1, 2>({0.0, -delta / (n_steps * dt)})), cp, bc,
                                        n_steps, dt);
        if (!res.converged)
          {
            ++failures;
            continue;
          }
        const double F        = -res.record.normal_force_on_body[1];
        const double F_el     = Ep * L * (delta - res.mean_penetration) / H;
        const double kp       = cp.penalty * res.sum_active_measure;
        const double g_series = delta * kb / (kb + kp);
        std::printf("%12.4e %10.0f %14.8e %14.8e %12.4e %12.4e %12.4e %10.3e %8u\n", cp.penalty, beta, F, F_el,
                    res.mean_penetration, res.record.max_penetration, g_series, res.mean_penetration / delta,
                    res.newton);
        const std::string tag = "eps*h/E=" + std::to_string(int(beta));
        check_rel(tag + ": F = E'(delta-g)L/H", F, F_el, 0.01);
        check_rel(tag + ": mean penetration = series springs", res.mean_penetration, g_series, 0.01);
        check(std::abs(res.record.normal_force_on_body[0]) < 1e-9 * F, tag + ": no tangential force (mu=0)",
              res.record.normal_force_on_body[0], 0, 1e-9 * F);
        check(res.record.n_active == nx + 1, tag + ": all top vertices active", res.record.n_active, nx + 1, 0);
        if (beta >= 100)
          check_rel(tag + ": F = E' delta L / H (penetration negligible)", F, Ep * L * delta / H, 0.01);
        if (previous_g > 0 && beta >= 100)
          check_rel(tag + ": g(eps/10)/g(eps) ~ 10 (g ~ 1/eps)", previous_g / res.mean_penetration, 10.0, 0.02);
        previous_g = res.mean_penetration;
      }
  }

  // --- 2. 3D compression (plane strain through fixed z faces).
  {
    MechanicalBoundaryConditions<3> bc;
    bc.fixed[0] = {{true, false, false}};
    bc.fixed[2] = {{false, true, false}};
    bc.fixed[4] = {{false, false, true}};
    bc.fixed[5] = {{false, false, true}};
    ContactParameters cp;
    const double      h3 = L / 6;
    cp.penalty           = 100 * E / h3;
    const Result res = run_block<3>({6, 3, 3}, flat_tool(H - delta, Tensor<1, 2>()), cp, bc, 1, 1.0);
    if (!res.converged)
      ++failures;
    else
      {
        const double F    = -res.record.normal_force_on_body[1];
        const double F_el = Ep * L * W * (delta - res.mean_penetration) / H;
        std::printf("\n3D compression (6x3x3 boxes, 648 tets): eps_N = %.3e, F = %.8e N, F_el = %.8e N, g_mean = "
                    "%.4e m, active %u\n",
                    cp.penalty, F, F_el, res.mean_penetration, res.record.n_active);
        check_rel("3D: F = E'(delta-g) L W / H", F, F_el, 0.01);
        check(res.record.n_active == 7 * 4, "3D: all top vertices active", res.record.n_active, 28, 0);
      }
  }

  // --- 3. Sliding with friction over a clamped block.
  {
    MechanicalBoundaryConditions<2> bc;
    bc.fixed[2] = {{true, true}};
    // The tool slides 10 µm per step, against a shear drag of the top of
    // ~1 µm: the block slips (|w| ≫ v_ε), it does not stick. It presses
    // down δ/4 per step so that every step has a non-zero Δu.
    const double V = 10.0, dt = 1e-6, n_steps = 4;
    std::printf("\nsliding: tool pressing %g m over %g steps while moving at %g m/s, dt = %g s\n", delta, n_steps, V,
                dt);
    for (const double mu : {0.1, 0.3})
      {
        ContactParameters cp;
        cp.penalty                 = 100 * E / h;
        cp.friction_coefficient    = mu;
        cp.regularization_velocity = 1e-3 * V;
        std::vector<ContactRecord<2>> history;
        const Result res = run_block<2>({nx, ny}, flat_tool(H, Tensor<1, 2>({V, -delta / (n_steps * dt)})), cp,
                                        bc, n_steps, dt, &history);
        if (!res.converged)
          {
            ++failures;
            continue;
          }
        for (unsigned int s = 0; s < history.size(); ++s)
          {
            const double fn = history[s].normal_force_on_body.norm(), ft = history[s].tangential_force_on_body[0];
            std::printf("  mu = %.2f step %u: F_N = %.6e N/m, F_T = %.6e N/m, F_T/F_N = %.6f, active %u\n", mu, s + 1,
                        fn, ft, ft / fn, history[s].n_active);
            check_rel("mu=" + std::to_string(mu).substr(0, 4) + " step " + std::to_string(s + 1) +
                        ": F_T/F_N = mu (body dragged along +x)",
                      ft / fn, mu, 0.01);
          }
        std::printf("  Newton iterations total: %u\n", res.newton);
      }
  }

  return test_checks::finish();
}
