// The paper's tool (rake 0, clearance 0, edge radius 0.4 mm, depth 0.6 mm)
// driven at 3.3333 m/s into the near face of an elastic block
// [0, 3.7] × [0, 1.8] mm clamped at the bottom and the far side, for a few
// steps of Δt = 1.33 µs, without remeshing. Checks:
//  - every Newton step converges;
//  - global equilibrium: the contact force on the body = −(reactions);
//  - the assembled tangent of the whole system, contact included, against
//    finite differences (MixedMechanics::tangent_check), with and without
//    friction;
//  - cutting and feed forces are positive and grow while the tool advances;
//  - the tool outline time series is written (tool-*.vtu, tool.pvd).
#include <deal.II/base/mpi.h>

#include <pfem_cut/constitutive/j2_plasticity.h>
#include <pfem_cut/contact/penalty_contact.h>
#include <pfem_cut/geometry/initial_geometry.h>
#include <pfem_cut/geometry/simplex_mesh.h>
#include <pfem_cut/mechanics/mixed_mechanics.h>

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "test_checks.h"

using namespace pfem_cut;

namespace
{
  using test_checks::check;
  using test_checks::failures;

  void
  run(double mu)
  {
    GeometryParameters geo = GeometryParameters::box({0, 0}, {3.7e-3, 1.8e-3}, {37, 18});
    // Far side and bottom share one id, so that reaction() counts their
    // common corner once.
    geo.boundary_regions = "7: (x < 1e-9) + (y < 1e-9)";
    const SimplexMesh<2> mesh = make_initial_mesh<2>(geo);
    Triangulation<2>     tria;
    build_triangulation(mesh, tria);

    NeoHooke model; // E = 210 GPa, ν = 0.3
    SolverParameters sp;
    MixedMechanics<2> mech(model, sp);
    mech.setup(tria);
    MechanicalBoundaryConditions<2> bc;
    bc.fixed[7] = {{true, true}}; // far side x = 0 and bottom: clamped

    ToolParameters tp; // the cut2d defaults: front 10 µm clear of x = 3.7 mm
    RigidTool<2>   tool(tp);
    tool.check_clear_of(mesh.vertices);
    ContactParameters cp; // ε_N = 1e17 Pa/m
    cp.friction_coefficient = mu;
    PenaltyContact<2> contact(tool, cp);

    const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("pfem_cut_contact_mini_cut_mu" + std::to_string(int(100 * mu)));
    std::filesystem::create_directories(dir);
    ToolOutput<2> out(tool, dir.string());
    out.write(0, 0.0);

    std::printf("\nmini cut, mu = %.2f: %u nodes, tool front at x = %.6g m\n", mu, tria.n_vertices(),
                tool.front_x(1.8e-3, 0));
    std::printf("%5s %12s %14s %14s %12s %8s %8s %12s\n", "step", "travel[m]", "Fc[N/m]", "Ff[N/m]", "g_max[m]",
                "active", "Newton", "equil.err");
    const double dt = 1.33e-6;
    double       t = 0, previous_fc = 0;
    for (unsigned int step = 1; step <= 14; ++step)
      {
        const NewtonReport rep = mech.solve_step(t, dt, bc, &contact);
        if (!rep.converged)
          {
            check(false, "step " + std::to_string(step) + " converges: " + rep.failure, 0, 0, 0);
            return;
          }
        if (step == 6)
          {
            // The whole tangent, contact included, at the converged state.
            const double err = mech.tangent_check(t, dt, bc, &contact, 1e-6);
            check(err < 1e-5, "mu=" + std::to_string(mu).substr(0, 4) + ": system tangent vs FD with contact", err, 0,
                  1e-5);
            // tangent_check leaves the trial state: re-solve to restore it.
            mech.solve_step(t, dt, bc, &contact);
          }
        if (rep.iterations > 6)
          {
            std::printf("      residuals:");
            for (const double x : rep.residuals)
              std::printf(" %.1e", x);
            std::printf(" (line-search cuts %u)\n", rep.line_search_cuts);
          }
        const ContactRecord<2> &r = contact.record();
        const Tensor<1, 2> reactions = mech.reaction(7);
        const double equilibrium = (reactions - r.force_on_tool).norm() / r.force_on_tool.norm();
        const double fc = contact.cutting_force(), ff = contact.feed_force();
        std::printf("%5u %12.4e %14.6e %14.6e %12.4e %8u %8u %12.3e\n", step, -tool.velocity()[0] * (t + dt), fc, ff,
                    r.max_penetration, r.n_active, rep.iterations, equilibrium);
        if (r.n_active > 0)
          {
            check(equilibrium < 1e-3, "step " + std::to_string(step) + ": contact force = -(reactions)", equilibrium,
                  0, 1e-3);
            // Frictionless, the flat rake face (normal −x) meets the block
            // first: Ff = 0 until the arc below the edge centre touches.
            check(fc > previous_fc && ff >= -1e-12 * fc, "step " + std::to_string(step) + ": Fc grows, Ff >= 0", fc,
                  previous_fc, 0);
            previous_fc = fc;
          }
        mech.commit();
        t += dt;
        out.write(step, t);
      }
    check(contact.record().n_active >= 4 && contact.feed_force() > 0, "edge arc in contact at the end: Ff > 0",
          contact.feed_force(), 0, 0);
    check(std::filesystem::exists(dir / "tool-00014.vtu") && std::filesystem::exists(dir / "tool.pvd"),
          "tool-00014.vtu and tool.pvd written", 1, 1, 0);
  }
} // namespace

int
main(int argc, char **argv)
{
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  run(0.0);
  run(0.2);
  return test_checks::finish();
}
