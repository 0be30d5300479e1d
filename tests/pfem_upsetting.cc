// PFEM large-strain scene: plane-strain upsetting of a
// J2 / Johnson-Cook block between rigid frictionless platens to a logarithmic
// strain > 2 with remeshing at every step and adaptive particle insertion
// (prm/validation/upsetting_remesh.prm), run through the real command line.
// Asserts:
//  * the run completes every step (summary.json status "completed"), 200+
//    steps, every one of them remeshed, no time-step cut-back;
//  * final log strain ln(h0/h) > 2 from the platen displacement time × v;
//  * the area change per remesh stays below 1e-3;
//  * the platen force agrees with the no-remesh run of the same scene
//    (--set Remeshing/Interval=0) within 1 % while ε < 0.1;
//  * frictionless upsetting is homogeneous: σ_yy = R_y/(thickness × current
//    width) matches the same model integrated at one point (plane strain,
//    tests/one_point.h) within TOL_ONE_POINT at every step.
// Prints the measured numbers (area change per remesh, particles inserted and
// removed, steps, wall time); doc/pfem_upsetting.md records them.
#include <pfem_cut/constitutive/constitutive_model.h>
#include <pfem_cut/core/command_line.h>

#include <deal.II/base/mpi.h>
#include <deal.II/base/parameter_handler.h>

#include <pfem_cut/core/simulator.h>

#include "one_point.h"
#include "scene_runner.h"

#include <cmath>
#include <fstream>
#include <iostream>
#include <iterator>
#include <sstream>

using namespace pfem_cut;

namespace
{
  const std::string scene = "prm/validation/upsetting_remesh.prm";
  constexpr double  L = 1e-3, v = 1.0; // block height [m], platen speed [m/s]
  constexpr double  TOL_REMESH    = 0.01;   // force against the no-remesh run, ε < 0.1
  constexpr double  TOL_ONE_POINT = 1e-8;   // as validation_homogeneous (fixed mesh); measured 4.7e-11

  std::string
  status_of(const std::string &dir)
  {
    std::ifstream     in(dir + "/summary.json");
    const std::string s((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const auto        k = s.find("\"status\": \"");
    if (k == std::string::npos)
      return "(no summary.json)";
    const auto b = k + 11;
    return s.substr(b, s.find('"', b) - b);
  }

  std::string
  fmt(double x)
  {
    std::ostringstream o;
    o.precision(3);
    o << x;
    return o.str();
  }

  bool
  check(bool ok, const std::string &what)
  {
    std::cout << (ok ? "PASS " : "FAIL ") << what << std::endl;
    return ok;
  }
} // namespace

int
main(int argc, char **argv)
{
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  bool                                     ok = true;

  // 1. The PFEM run, remeshing every step.
  const std::string out = "pfem_upsetting";
  const int         rc  = testing::run_scene(scene, out);
  const std::string status = status_of(out);
  ok = check(rc == 0 && status == "completed", "remeshed run: exit code " + std::to_string(rc) + ", status '" + status + "'") && ok;
  if (!ok)
    return 1;

  ParameterHandler prm;
  declare_all_parameters(prm);
  prm.parse_input(std::string(PFEM_CUT_SOURCE_DIR) + "/" + scene);
  const auto model = ConstitutiveModelFactory::create(prm);
  prm.enter_subsection("Time");
  const double       dt      = prm.get_double("Time step");
  const unsigned int n_steps = prm.get_integer("Number of steps");
  prm.leave_subsection();
  prm.enter_subsection("Physics");
  const double thickness = prm.get_double("Thickness");
  prm.leave_subsection();

  const auto           summary = testing::read_summary(out);
  const testing::Table stats   = testing::read_csv(out + "/statistics.csv");
  const auto time = stats.column("time"), ry = stats.column("reaction_3_y"), ux = stats.column("validation_value");
  const double final_strain = -std::log(1 - time.back() * v / L);

  std::cout << "steps " << time.size() << " (nominal " << n_steps << "), remeshes " << summary.at("remeshes")
            << ", time-step cut-backs " << summary.at("time_step_cut_backs") << ", particles inserted "
            << summary.at("particles_inserted") << ", removed " << summary.at("particles_removed")
            << ", final nodes " << summary.at("n_nodes") << ", cells " << summary.at("n_cells")
            << ", max |ΔA/A| per remesh " << summary.at("max_remesh_measure_change") << ", Newton iterations "
            << summary.at("newton_iterations_total") << ", wall " << summary.at("wall_seconds") << " s"
            << std::endl;
  ok = check(time.size() >= 200 && summary.at("remeshes") + 1 >= time.size(),
             "200+ steps, each remeshed: " + std::to_string(time.size()) + " steps") && ok;
  ok = check(summary.at("time_step_cut_backs") == 0, "no failed (cut-back) step") && ok;
  ok = check(final_strain > 2, "final log strain " + fmt(final_strain) + " > 2") && ok;
  // The requirement: below 0.1 % per remesh on a strongly deformed block.
  ok = check(summary.at("max_remesh_measure_change") < 1e-3,
             "max area change per remesh " + fmt(summary.at("max_remesh_measure_change")) + " < 1e-3") && ok;

  // 2. The same scene on a fixed mesh, over its small-strain part.
  const std::string out0 = "pfem_upsetting_no_remesh";
  const int rc0 = testing::run_scene(scene, out0, {"Remeshing/Interval=0", "Time/Number of steps=30"});
  ok = check(rc0 == 0 && status_of(out0) == "completed", "no-remesh run, 30 steps") && ok;
  const testing::Table stats0 = testing::read_csv(out0 + "/statistics.csv");
  const auto           time0 = stats0.column("time"), ry0 = stats0.column("reaction_3_y");
  double               worst_remesh = 0, eps_compared = 0;
  unsigned int         compared = 0;
  for (unsigned int i = 0; i < time.size(); ++i)
    {
      const double eps = -std::log(1 - time[i] * v / L);
      if (eps >= 0.1)
        break;
      for (unsigned int j = 0; j < time0.size(); ++j)
        if (std::abs(time0[j] - time[i]) < 1e-6 * dt)
          {
            worst_remesh = std::max(worst_remesh, std::abs(ry[i] - ry0[j]) / std::abs(ry0[j]));
            eps_compared = eps;
            ++compared;
          }
    }
  ok = check(compared >= 20 && worst_remesh < TOL_REMESH,
             "force against the no-remesh run over " + std::to_string(compared) + " steps up to ε = " +
               fmt(eps_compared) + ": max relative difference " + fmt(worst_remesh) +
               " (tolerance 0.01)") && ok;

  // 3. The one-point plane-strain reference at every step.
  testing::OnePoint point{*model, 2};
  double            worst = 0, worst_eps = 0, t_prev = 0, sigma_end = 0, sigma_fe_end = 0;
  for (unsigned int i = 0; i < time.size(); ++i)
    {
      const auto [sigma, lat] = point.step(1 - time[i] * v / L, time[i] - t_prev);
      t_prev                  = time[i];
      const double sigma_fe   = ry[i] / (thickness * (L + ux[i]));
      const double e          = std::abs(sigma_fe - sigma) / std::abs(sigma);
      if (e > worst)
        {
          worst     = e;
          worst_eps = -std::log(1 - time[i] * v / L);
        }
      sigma_end    = sigma;
      sigma_fe_end = sigma_fe;
    }
  std::cout << "final σ_yy: FE " << sigma_fe_end << " Pa, one point " << sigma_end << " Pa" << std::endl;
  ok = check(worst < TOL_ONE_POINT, "σ_yy against the one-point reference: max relative error " +
                                      fmt(worst) + " at ε = " + fmt(worst_eps) +
                                      " (tolerance " + fmt(TOL_ONE_POINT) + ")") && ok;
  return ok ? 0 : 1;
}
