// Bad input gives a one-line error that names the parameter and the file,
// exit code 2, and no output folder.
#include <deal.II/base/mpi.h>

#include "scene_runner.h"

#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

using namespace pfem_cut;

namespace
{
  int failures = 0;

  void
  expect_error(const std::string &label, const std::string &prm_text, const std::vector<std::string> &overrides,
               const std::string &must_name)
  {
    const std::string file = "bad_" + std::to_string(failures) + "_" + std::to_string(std::hash<std::string>()(label) % 1000) + ".prm";
    const std::string out  = "bad_output_" + file;
    std::filesystem::remove_all(out);
    if (!prm_text.empty())
      std::ofstream(file) << prm_text;
    std::vector<std::string> args = {"pfem_cut", prm_text.empty() ? "no_such_file.prm" : file};
    for (const auto &o : overrides)
      args.insert(args.end(), {"--set", o});
    args.insert(args.end(), {"--set", "Output/Output directory=" + out});
    std::vector<char *> argv;
    for (auto &a : args)
      argv.push_back(a.data());

    std::stringstream captured;
    auto             *old = std::cerr.rdbuf(captured.rdbuf());
    const int         rc  = main_program(argv.size(), argv.data());
    std::cerr.rdbuf(old);
    const std::string msg = captured.str();
    const bool        one_line = std::count(msg.begin(), msg.end(), '\n') == 1;
    const bool        ok = rc == 2 && one_line && msg.find(must_name) != std::string::npos &&
                    msg.find(args[1]) != std::string::npos && !std::filesystem::exists(out);
    std::cout << (ok ? "PASS " : "FAIL ") << label << ": exit " << rc << ", message: " << msg;
    failures += !ok;
  }
} // namespace

int
main(int argc, char **argv)
{
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  const std::string good = "set Dimension = 2\nsubsection Time\n  set Number of steps = 1\nend\n";
  expect_error("unknown parameter", good + "set Bogus entry = 1\n", {}, "Bogus entry");
  expect_error("bad value", "set Dimension = 4\n", {}, "Dimension");
  expect_error("missing file", "", {}, "no such parameter file");
  expect_error("negative modulus", good, {"Constitutive model/J2 plasticity/Young modulus=-2e11"}, "Young modulus");
  expect_error("incompressible ν for a compressible law", good, {"Constitutive model/neo-hooke/Poisson ratio=0.5",
               "Constitutive model/Model name=neo-hooke"}, "Poisson ratio");
  expect_error("unknown model name", good + "subsection Constitutive model\n  set Model name = granite\nend\n", {},
               "Model name");
  expect_error("unknown --set parameter", good, {"Solver/Warp factor=9"}, "Solver/Warp factor");
  expect_error("Tmelt below T0", good, {"Constitutive model/J2 plasticity/Johnson-Cook/Tmelt=200"}, "Tmelt");
  expect_error("malformed boundary condition", good, {"Boundary conditions/Fixed=0 xy"}, "Boundary conditions/Fixed");
  expect_error("bad component", good, {"Boundary conditions/Fixed=0: xq"}, "Boundary conditions/Fixed");
  expect_error("jitter seed without jitter", good, {"Geometry/Jitter seed=3"}, "Geometry/Jitter seed");
  // A condition on a boundary id that no face of the initial mesh carries
  // would act nowhere: the message lists the ids that exist.
  expect_error("fixed on a missing id", good, {"Boundary conditions/Fixed=7: xy"}, "Boundary conditions/Fixed: boundary id 7");
  expect_error("velocity on a missing id", good, {"Boundary conditions/Velocity=9: y = 0 1"}, "ids: 0, 1, 2, 3");
  expect_error("traction on a missing id", good, {"Boundary conditions/Traction=12: 0 1"}, "Boundary conditions/Traction");
  expect_error("reaction on a missing id", good, {"Boundary conditions/Reaction boundaries=5"},
               "Boundary conditions/Reaction boundaries");
  expect_error("convection on a missing id", good, {"Thermal/Enabled=true", "Thermal/Convection=8: 10, 293"},
               "Thermal/Convection: boundary id 8");
  expect_error("prescribed temperature on a missing id", good,
               {"Thermal/Enabled=true", "Thermal/Prescribed temperature=6: 300"}, "Thermal/Prescribed temperature");
  expect_error("prescribed flux on a missing id", good, {"Thermal/Enabled=true", "Thermal/Prescribed flux=4: 1e3"},
               "Thermal/Prescribed flux");
  expect_error("validation reaction on a missing id", good,
               {"Validation/Quantity=reaction", "Validation/Boundary id=6"}, "Validation/Boundary id");
  expect_error("region that swallows a whole side", good,
               {"Geometry/Boundary regions=6: y < 1e-12", "Boundary conditions/Fixed=2: xy"}, "boundary id 2 is on no face");
  // Resolutions beyond the machine are refused before anything is built.
  expect_error("absurd subdivisions", good, {"Geometry/Subdivisions=100000, 100000"}, "Geometry/Subdivisions: gives");
  expect_error("more memory than available", good,
               {"Dimension=3", "Geometry/Lower corner=0, 0, 0", "Geometry/Upper corner=1, 1, 1",
                "Geometry/Subdivisions=300, 300, 300"},
               "MemAvailable");
  expect_error("only comments", "# nothing set\n\n", {}, "parameter file: sets no parameter");
  expect_error("nan in a boundary velocity", good, {"Boundary conditions/Velocity=3: y = 0 nan"},
               "Boundary conditions/Velocity: 'nan' is not a finite number");
  expect_error("boundary listed twice", good, {"Boundary conditions/Fixed=2: x; 2: y"}, "boundary 2 listed twice");
  std::cout << (failures ? "FAILED" : "all passed") << std::endl;
  return failures ? 1 : 0;
}
