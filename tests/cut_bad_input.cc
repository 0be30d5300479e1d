// Bad input to the cutting scene, through the real command line: pfem_cut
// prm/cut2d.prm with one --set override each. Every case must exit with code 2,
// print exactly one line on stderr that names the parameter (full path) and the
// file, and leave no output folder, i.e. stop before any step runs.
//
// Cases: a tool that starts inside the workpiece; a tool that self-intersects
// (rake + clearance >= 90°); a non-positive penalty; a cutting depth larger than
// the block; α too small; Minimum element size > Maximum element size;
// TOL (Remeshing/Refinement tolerance) <= 0; non-positive conductivity and heat
// capacity; χ outside [0, 1]; Tmelt <= T0. A good control (1 step) must run.
#include <deal.II/base/mpi.h>

#include "scene_runner.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

using namespace pfem_cut;

namespace
{
  int          failures = 0;
  unsigned int counter  = 0;

  const std::string scene = std::string(PFEM_CUT_SOURCE_DIR) + "/prm/cut2d.prm";

  int
  run(const std::vector<std::string> &overrides, const std::string &out, std::string &err)
  {
    std::vector<std::string> args = {"pfem_cut", scene};
    for (const auto &o : overrides)
      args.insert(args.end(), {"--set", o});
    args.insert(args.end(), {"--set", "Output/Output directory=" + out, "--set", "Output/Quiet=true"});
    std::vector<char *> argv;
    for (auto &a : args)
      argv.push_back(a.data());
    std::stringstream captured;
    auto             *old = std::cerr.rdbuf(captured.rdbuf());
    int               rc  = -1;
    try
      {
        rc = main_program(argv.size(), argv.data());
      }
    catch (const std::exception &e)
      {
        captured << "uncaught exception: " << e.what() << "\n";
      }
    std::cerr.rdbuf(old);
    err = captured.str();
    return rc;
  }

  void
  expect_error(const std::string &label, const std::vector<std::string> &overrides, const std::string &parameter)
  {
    const std::string out = "cut_bad_output_" + std::to_string(counter++);
    std::filesystem::remove_all(out);
    std::string   msg;
    const int     rc       = run(overrides, out, msg);
    const bool    one_line = std::count(msg.begin(), msg.end(), '\n') == 1;
    const bool    named    = msg.find(parameter) != std::string::npos;
    const bool    file     = msg.find("cut2d.prm") != std::string::npos;
    const bool    no_out   = !std::filesystem::exists(out);
    const bool    ok       = rc == 2 && one_line && named && file && no_out;
    std::cout << (ok ? "PASS " : "FAIL ") << label << ": exit " << rc << (one_line ? "" : ", not one line")
              << (named ? "" : ", does not name " + parameter) << (file ? "" : ", does not name the file")
              << (no_out ? "" : ", wrote " + out) << "\n     message: " << msg << (msg.empty() ? "\n" : "");
    failures += !ok;
    std::filesystem::remove_all(out);
  }
} // namespace

int
main(int argc, char **argv)
{
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  const std::string jc = "Constitutive model/J2 plasticity/Johnson-Cook/";

  // --- Tool and contact.
  // The front of the cut2d tool is at tip x − r = 3.5 mm < 3.7 mm: inside the block.
  expect_error("tool starts inside the workpiece", {"Tool/Tip position=3.9e-3, 1.2e-3"}, "Tool/Tip position");
  // The rake-6 tool of prm/cut2d_rake6.prm with its front at 3.71 − 0.02 = 3.69 mm.
  expect_error("tool overlaps the near-face corner (rake 6, r 0.02 mm, tip x 3.71 mm)",
               {"Tool/Rake angle=6", "Tool/Edge radius=0.02e-3", "Tool/Tip position=3.71e-3, 1.2e-3"},
               "Tool/Tip position");
  expect_error("self-intersecting tool: rake 40 + clearance 50", {"Tool/Rake angle=40", "Tool/Clearance angle=50"},
               "Tool/Clearance angle");
  expect_error("self-intersecting tool: rake 6 + clearance 89", {"Tool/Rake angle=6", "Tool/Clearance angle=89"},
               "Tool/Clearance angle");
  expect_error("penalty 0", {"Contact/Penalty=0"}, "Contact/Penalty");
  expect_error("penalty < 0", {"Contact/Penalty=-1e16"}, "Contact/Penalty");
  expect_error("flank length < 0", {"Tool/Flank length=-1e-4"}, "Tool/Flank length");
  expect_error("cutting depth 1.9 mm > block height 1.8 mm", {"Tool/Tip position=4.11e-3, -0.1e-3"},
               "Tool/Tip position");
  expect_error("cutting depth = block height", {"Tool/Tip position=4.11e-3, 0"}, "Tool/Tip position");

  // --- Remeshing.
  expect_error("alpha 0.5 too small", {"Remeshing/Alpha=0.5"}, "Remeshing/Alpha");
  expect_error("min element size > max", {"Remeshing/Minimum element size=1e-4", "Remeshing/Maximum element size=5e-5"},
               "Remeshing/Maximum element size");
  expect_error("TOL = 0", {"Remeshing/Refinement tolerance=0"}, "Remeshing/Refinement tolerance");
  expect_error("TOL < 0", {"Remeshing/Refinement tolerance=-1"}, "Remeshing/Refinement tolerance");

  // --- Thermal.
  expect_error("conductivity 0", {"Thermal/Conductivity=0"}, "Thermal/Conductivity");
  expect_error("conductivity < 0", {"Thermal/Conductivity=-14"}, "Thermal/Conductivity");
  expect_error("heat capacity 0", {"Thermal/Heat capacity=0"}, "Thermal/Heat capacity");
  expect_error("heat capacity < 0", {"Thermal/Heat capacity=-3.5e6"}, "Thermal/Heat capacity");
  expect_error("chi > 1", {"Thermal/Taylor-Quinney coefficient=1.1"}, "Thermal/Taylor-Quinney coefficient");
  expect_error("chi < 0", {"Thermal/Taylor-Quinney coefficient=-0.1"}, "Thermal/Taylor-Quinney coefficient");
  expect_error("Tmelt = T0", {jc + "Tmelt=293.15"}, jc + "Tmelt");
  expect_error("Tmelt < T0", {jc + "Tmelt=200"}, jc + "Tmelt");

  // --- Control: the unmodified scene (one step, coarse) runs and writes its output.
  {
    const std::string out = "cut_bad_output_control";
    std::filesystem::remove_all(out);
    // Snapshots of an earlier, longer run in the same folder must go; other
    // files stay.
    std::filesystem::create_directories(out);
    for (const std::string f : {"cells-09999.csv", "fields-09999.vtu", "tool-09999.csv", "notes.txt"})
      std::ofstream(out + "/" + f) << "stale\n";
    std::string msg;
    const int   rc = run({"Time/Number of steps=1", "Geometry/Subdivisions=37, 18", "Output/Output interval=0",
                          "Output/Write CSV snapshots=false"},
                         out, msg);
    const bool ok = rc == 0 && std::filesystem::exists(out + "/forces.csv");
    std::cout << (ok ? "PASS " : "FAIL ") << "control: cut2d.prm, 1 step, runs: exit " << rc << " " << msg << "\n";
    failures += !ok;
    const bool cleaned = !std::filesystem::exists(out + "/cells-09999.csv") &&
                         !std::filesystem::exists(out + "/fields-09999.vtu") &&
                         !std::filesystem::exists(out + "/tool-09999.csv") && std::filesystem::exists(out + "/notes.txt");
    std::cout << (cleaned ? "PASS " : "FAIL ")
              << "control: the snapshots of an earlier run are removed, notes.txt is kept\n";
    failures += !cleaned;
  }

  std::cout << (failures ? "FAILED" : "all passed") << std::endl;
  return failures ? 1 : 0;
}
