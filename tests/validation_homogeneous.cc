// Validation: homogeneous uniaxial loading to a logarithmic strain of 1,
// plane strain (prm/validation/uniaxial_2d.prm, compression, Johnson-Cook)
// and 3D (prm/validation/uniaxial_3d.prm, tension, saturation hardening).
// The finite-element run must reproduce, at every step, the same model
// integrated at one point with the lateral stretch found from τ_11 = 0:
// axial Cauchy stress and lateral stretch within 1e-8 relative. The
// statistics.csv `measure` (the body's area/volume) must be that of the
// homogeneously stretched block, L^dim × axial × lateral^(dim-1), to 1e-9
// (statistics.csv has 10 significant digits; measured 3e-11 and 6e-11).
#include <pfem_cut/constitutive/constitutive_model.h>
#include <pfem_cut/core/command_line.h>

#include <deal.II/base/mpi.h>
#include <deal.II/base/parameter_handler.h>

#include <pfem_cut/core/simulator.h>

#include "one_point.h"
#include "scene_runner.h"

#include <cmath>
#include <iostream>

using namespace pfem_cut;

namespace
{
  bool
  validate(const std::string &scene, unsigned int dim)
  {
    const std::string out  = "homogeneous_" + std::to_string(dim) + "d";
    const std::string file = std::string(PFEM_CUT_SOURCE_DIR) + "/prm/validation/" + scene;
    if (testing::run_scene("prm/validation/" + scene, out) != 0)
      {
        std::cout << "FAIL " << scene << ": the run failed" << std::endl;
        return false;
      }

    // The same parameters build the model for the one-point integration.
    ParameterHandler prm;
    declare_all_parameters(prm);
    prm.parse_input(file);
    const auto model = ConstitutiveModelFactory::create(prm);
    prm.enter_subsection("Time");
    const double dt = prm.get_double("Time step");
    prm.leave_subsection();
    prm.enter_subsection("Physics");
    const double thickness = prm.get_double("Thickness");
    prm.leave_subsection();

    const testing::Table stats = testing::read_csv(out + "/statistics.csv");
    const auto           time = stats.column("time"), ry = stats.column("reaction_3_y"),
               ux = stats.column("validation_value"), measure = stats.column("measure");
    const double L = 1e-3, v = prm.get_integer("Dimension") == 2 ? -1.0 : 1.0;

    testing::OnePoint point{*model, dim};
    double            worst_stress = 0, worst_stretch = 0, worst_measure = 0, final_strain = 0, final_stress = 0;
    for (unsigned int i = 0; i < time.size(); ++i)
      {
        const double t      = time[i];
        const double ax     = 1 + v * t / L;
        const auto [sigma, lat] = point.step(ax, dt);
        const double lat_fe = 1 + ux[i] / L;
        // Reaction per unit thickness over the current face width(s).
        const double area     = dim == 2 ? thickness * L * lat_fe : L * L * lat_fe * lat_fe;
        const double sigma_fe = ry[i] / area;
        worst_stress  = std::max(worst_stress, std::abs(sigma_fe - sigma) / std::abs(sigma));
        worst_stretch = std::max(worst_stretch, std::abs(lat_fe - lat) / lat);
        const double exact_measure = std::pow(L, dim) * ax * std::pow(lat_fe, dim - 1.0);
        worst_measure = std::max(worst_measure, std::abs(measure[i] - exact_measure) / exact_measure);
        final_strain  = std::log(ax);
        final_stress  = sigma;
      }
    const bool ok = worst_stress < 1e-8 && worst_stretch < 1e-8 && worst_measure < 1e-9 &&
                    std::abs(final_strain) >= 1.0 - 1e-9 && time.size() == 100;
    std::cout << (ok ? "PASS " : "FAIL ") << scene << ": " << time.size() << " steps to ε = " << final_strain
              << ", final σ = " << final_stress << " Pa; max relative error: stress " << worst_stress
              << ", lateral stretch " << worst_stretch << " (tolerance 1e-8), measure " << worst_measure
              << " (tolerance 1e-9)" << std::endl;
    return ok;
  }
} // namespace

int
main(int argc, char **argv)
{
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  bool ok = validate("uniaxial_2d.prm", 2);
  ok      = validate("uniaxial_3d.prm", 3) && ok;
  return ok ? 0 : 1;
}
