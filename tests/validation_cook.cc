// Validation: Cook's membrane, nearly incompressible Neo-Hooke (ν = 0.4999),
// prm/validation/cook_membrane.prm. The vertical tip displacement converges
// under mesh refinement without locking: each refinement increases it, the
// differences shrink, and the second-finest mesh lies within 1% of the
// finest. Without PPP the pressure is rough and the coarse meshes stiffer.
#include <deal.II/base/mpi.h>

#include "scene_runner.h"

#include <cmath>
#include <iostream>

using namespace pfem_cut;

int
main(int argc, char **argv)
{
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  const std::string                        scene = "prm/validation/cook_membrane.prm";
  std::vector<unsigned int>                meshes = {4, 8, 16, 32, 64};
  std::vector<double>                      tip;
  bool                                     ok = true;
  for (const unsigned int n : meshes)
    {
      const std::string out = "cook_" + std::to_string(n);
      const std::string sub = std::to_string(n) + "," + std::to_string(n);
      if (testing::run_scene(scene, out, {"Geometry/Subdivisions=" + sub, "Output/Output interval=0"}) != 0)
        {
          std::cout << "FAIL: run on " << n << "x" << n << " failed" << std::endl;
          return 1;
        }
      tip.push_back(testing::read_summary(out).at("value"));
      std::cout << n << "x" << n << ": tip displacement " << tip.back() << " m" << std::endl;
    }
  for (unsigned int i = 1; i < tip.size(); ++i)
    ok = ok && tip[i] > tip[i - 1];
  for (unsigned int i = 2; i < tip.size(); ++i)
    ok = ok && (tip[i] - tip[i - 1]) < 0.7 * (tip[i - 1] - tip[i - 2]);
  const double last = std::abs(tip[tip.size() - 2] - tip.back()) / tip.back();
  ok                = ok && last < 0.01;
  std::cout << (ok ? "PASS" : "FAIL") << ": monotone convergence, 32x32 within " << 100 * last
            << "% of 64x64 (tolerance 1%)" << std::endl;

  // PPP matters: pressure roughness and coarse-mesh stiffness without it.
  testing::run_scene(scene, "cook_ppp", {"Geometry/Subdivisions=8,8", "Output/Output interval=0"});
  testing::run_scene(scene, "cook_noppp",
                     {"Geometry/Subdivisions=8,8", "Output/Output interval=0", "Solver/PPP alpha=0"});
  const auto   with = testing::read_summary("cook_ppp"), without = testing::read_summary("cook_noppp");
  const double r_with = with.at("pressure_roughness"), r_without = without.at("pressure_roughness");
  const bool   ppp_ok = r_without > 3 * r_with && without.at("value") < with.at("value");
  std::cout << (ppp_ok ? "PASS" : "FAIL") << ": 8x8 pressure roughness " << r_with << " with PPP, "
            << r_without << " without (must be > 3x); tip " << with.at("value") << " vs "
            << without.at("value") << " m (without PPP stiffer)" << std::endl;
  return ok && ppp_ok ? 0 : 1;
}
