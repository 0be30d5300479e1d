// Validation: Prandtl's smooth flat punch on a J2 half-space (E/σ_y = 1000,
// plane strain), prm/validation/prandtl_punch.prm. The mean punch pressure
// approaches (2+π)σ_y/√3 = 2.9685 σ_y: within 3% on the finest (graded
// 64×40) mesh, and closer than on the coarser 32×20 mesh.
// PPP matters: for a nearly incompressible elastic range (ν = 0.49) the
// pressure of P1/P1 without PPP is more than twice as rough.
#include <deal.II/base/mpi.h>

#include "scene_runner.h"

#include <cmath>
#include <iostream>

using namespace pfem_cut;

int
main(int argc, char **argv)
{
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  const std::string                        scene = "prm/validation/prandtl_punch.prm";
  const double                             exact = (2 + M_PI) / std::sqrt(3.0);
  bool                                     ok    = true;

  std::vector<double> errors;
  for (const std::string mesh : {"32,20", "64,40"})
    {
      const std::string out = "prandtl_" + mesh.substr(0, 2);
      if (testing::run_scene(scene, out, {"Geometry/Subdivisions=" + mesh, "Output/Output interval=0"}) != 0)
        {
          std::cout << "FAIL: run on " << mesh << " failed" << std::endl;
          return 1;
        }
      const double p = testing::read_summary(out).at("value");
      errors.push_back(std::abs(p - exact) / exact);
      std::cout << mesh << ": p/σ_y = " << p << ", exact " << exact << ", error " << 100 * errors.back() << "%"
                << std::endl;
    }
  ok = errors.back() < 0.03 && errors.back() < errors.front();
  std::cout << (ok ? "PASS" : "FAIL") << ": finest-mesh error " << 100 * errors.back()
            << "% (tolerance 3%), decreasing with refinement" << std::endl;

  const std::vector<std::string> nearly_incompressible = {"Geometry/Subdivisions=32,20", "Output/Output interval=0",
                                                          "Constitutive model/J2 plasticity/Poisson ratio=0.49"};
  auto no_ppp = nearly_incompressible;
  no_ppp.push_back("Solver/PPP alpha=0");
  const int    rc1 = testing::run_scene(scene, "prandtl_ppp", nearly_incompressible);
  const int    rc2 = testing::run_scene(scene, "prandtl_noppp", no_ppp);
  const double r_with = testing::read_summary("prandtl_ppp").at("pressure_roughness");
  const double r_without = testing::read_summary("prandtl_noppp").at("pressure_roughness");
  const bool   ppp_ok = rc1 == 0 && rc2 == 0 && r_without > 2 * r_with;
  std::cout << (ppp_ok ? "PASS" : "FAIL") << ": ν = 0.49, pressure roughness " << r_with << " with PPP, " << r_without
            << " without (must be > 2x)" << std::endl;
  return ok && ppp_ok ? 0 : 1;
}
