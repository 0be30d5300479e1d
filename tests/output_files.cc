// Which snapshot files a short cut (prm/cut2d.prm, 3 steps, a snapshot every
// step) writes: with Output/Write VTU = false there are neither VTU files nor
// a fields.pvd; with VTU on, fields.pvd lists exactly the VTU files written.
#include <deal.II/base/mpi.h>

#include "scene_runner.h"
#include "test_checks.h"

#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>

using namespace pfem_cut;
using test_checks::check;

namespace
{
  namespace fs = std::filesystem;

  int
  run_short_cut(const std::string &out, bool vtu)
  {
    fs::remove_all(out);
    return testing::run_scene("prm/cut2d.prm", out,
                              {"Time/Number of steps=3", "Output/Output interval=1", "Output/Write HDF5=false",
                               "Output/Write CSV snapshots=false",
                               std::string("Output/Write VTU=") + (vtu ? "true" : "false")});
  }

  std::set<std::string>
  files_matching(const std::string &dir, const std::regex &pattern)
  {
    std::set<std::string> names;
    for (const auto &entry : fs::directory_iterator(dir))
      if (std::regex_match(entry.path().filename().string(), pattern))
        names.insert(entry.path().filename().string());
    return names;
  }

  /// The file="..." entries of a pvd collection.
  std::set<std::string>
  pvd_entries(const std::string &file)
  {
    std::ifstream         in(file);
    std::stringstream     text;
    std::set<std::string> names;
    text << in.rdbuf();
    const std::string s = text.str();
    const std::regex  entry(R"rx(file="([^"]+)")rx");
    for (auto it = std::sregex_iterator(s.begin(), s.end(), entry); it != std::sregex_iterator(); ++it)
      names.insert((*it)[1]);
    return names;
  }
} // namespace

int
main(int argc, char **argv)
{
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  const std::regex                         vtu_file(R"(fields-[0-9]{5}\.vtu)");

  const std::string off = "output_files_vtu_off";
  check(run_short_cut(off, false) == 0, "VTU off: the run completes", 0, 0, 0);
  check(files_matching(off, vtu_file).empty(), "VTU off: no fields-*.vtu", files_matching(off, vtu_file).size(), 0,
        0);
  check(!fs::exists(off + "/fields.pvd"), "VTU off: no fields.pvd", fs::exists(off + "/fields.pvd"), 0, 0);
  check(fs::exists(off + "/tool.pvd"), "VTU off: the tool outline is still written", fs::exists(off + "/tool.pvd"), 1,
        0);

  const std::string on = "output_files_vtu_on";
  check(run_short_cut(on, true) == 0, "VTU on: the run completes", 0, 0, 0);
  const std::set<std::string> written = files_matching(on, vtu_file), listed = pvd_entries(on + "/fields.pvd");
  check(written.size() == 4, "VTU on: steps 0..3 written", written.size(), 4, 0);
  check(listed == written, "VTU on: fields.pvd lists exactly the VTU files", listed.size(), written.size(), 0);
  return test_checks::failures == 0 ? 0 : 1;
}
