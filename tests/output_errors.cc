// Output that cannot be written ends the run with one line naming the file:
// an output folder that cannot be created is bad input (exit 2, nothing
// created); a write that fails (a full disk, simulated by a file that is a
// link to /dev/full) stops the run (exit 1) and removes the incomplete file.
#include <deal.II/base/mpi.h>

#include <pfem_cut/base/checked_output.h>

#include "scene_runner.h"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <stdexcept>

using namespace pfem_cut;
namespace fs = std::filesystem;

namespace
{
  int failures = 0;

  void
  check(bool ok, const std::string &label, const std::string &detail)
  {
    std::cout << (ok ? "PASS " : "FAIL ") << label << ": " << detail;
    if (detail.empty() || detail.back() != '\n')
      std::cout << '\n';
    failures += !ok;
  }

  /// Runs the scene with file descriptor 2 (std::cerr and C's stderr, where
  /// HDF5 would print) redirected; returns the exit code and what it printed.
  std::pair<int, std::string>
  run_capturing_stderr(const std::string &scene, const std::string &out, const std::vector<std::string> &overrides)
  {
    const std::string captured = "output_errors_stderr.txt";
    std::cerr.flush();
    const int saved = ::dup(2);
    const int fd    = ::open(captured.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(fd, 2);
    ::close(fd);
    const int rc = testing::run_scene(scene, out, overrides);
    std::cerr.flush();
    ::dup2(saved, 2);
    ::close(saved);
    std::ifstream     in(captured);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    return {rc, text};
  }

  bool
  one_line_naming(const std::string &text, const std::string &name)
  {
    return std::count(text.begin(), text.end(), '\n') == 1 && text.find(name) != std::string::npos;
  }

  void
  expect_unwritable_folder(const std::string &label, const std::string &out)
  {
    const auto [rc, text] = run_capturing_stderr("prm/validation/uniaxial_2d.prm", out, {"Time/Number of steps=1"});
    check(rc == 2 && one_line_naming(text, "Output/Output directory") && !fs::exists(out), label,
          "exit " + std::to_string(rc) + ", " + text);
  }

  /// `file` in the output folder is a link to /dev/full: every write to it
  /// fails with ENOSPC, as on a full disk. The device itself must survive.
  void
  expect_full_disk(const std::string &label, const std::string &scene, const std::string &file,
                   std::vector<std::string> overrides, const std::string &reason = "No space left on device")
  {
    const fs::path out = "output_errors_" + fs::path(file).stem().string();
    fs::remove_all(out);
    fs::create_directories(out);
    fs::create_symlink("/dev/full", out / file);
    const auto [rc, text] = run_capturing_stderr(scene, out.string(), overrides);
    check(rc == 1 && one_line_naming(text, "cannot write " + (out / file).string()) &&
            text.find(reason) != std::string::npos && fs::is_character_file("/dev/full"),
          label, "exit " + std::to_string(rc) + ", " + text);
  }

  /// HDF5 cannot recover from a failed write: pfem_cut ends the process at
  /// once, so this case runs the program, not main_program().
  void
  expect_full_disk_hdf5()
  {
    const fs::path out = "output_errors_hdf5";
    fs::remove_all(out);
    fs::create_directories(out);
    fs::create_symlink("/dev/full", out / "fields-00000.h5");
    const std::string command = std::string(PFEM_CUT_BINARY) + " " + PFEM_CUT_SOURCE_DIR +
                                "/prm/validation/uniaxial_2d.prm --set Output/Quiet=true --set "
                                "'Output/Output directory=" + out.string() + "' --set 'Time/Number of steps=1' "
                                "--set 'Output/Write HDF5=true' --set 'Output/Output interval=1' > output_errors_hdf5.stdout 2> output_errors_hdf5.stderr";
    const int         status = std::system(command.c_str());
    std::ifstream     in("output_errors_hdf5.stderr");
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    check(WIFEXITED(status) && WEXITSTATUS(status) == 1 &&
            one_line_naming(text, "cannot write " + (out / "fields-00000.h5").string()),
          "full disk: fields-00000.h5 (HDF5)", "status " + std::to_string(status) + ", " + text);
  }

  /// The writer's error path without a scene.
  void
  expect_close_written_throws()
  {
    std::ofstream full("/dev/full");
    full << std::string(1 << 16, 'x');
    std::string message;
    try
      {
        close_written(full, "/dev/full");
      }
    catch (const std::runtime_error &e)
      {
        message = e.what();
      }
    check(message.find("cannot write /dev/full: No space left on device") != std::string::npos,
          "close_written on /dev/full", message);
  }
} // namespace

int
main(int argc, char **argv)
{
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  if (!fs::is_character_file("/dev/full"))
    {
      std::cout << "FAIL /dev/full is not the full-disk device" << std::endl;
      return 1;
    }
  expect_close_written_throws();

  std::ofstream("output_errors_plain_file") << "a file, not a folder\n";
  expect_unwritable_folder("folder under a regular file", "output_errors_plain_file/out");
  expect_unwritable_folder("folder in /proc", "/proc/pfem_cut_output_errors/out");

  const std::vector<std::string> two_steps = {"Time/Number of steps=2", "Output/Output interval=1"};
  const std::string              uniaxial  = "prm/validation/uniaxial_2d.prm";
  expect_full_disk("full disk: parameters.prm", uniaxial, "parameters.prm", two_steps);
  expect_full_disk("full disk: log.txt", uniaxial, "log.txt", two_steps);
  expect_full_disk("full disk: statistics.csv", uniaxial, "statistics.csv", two_steps);
  // summary.json is written to summary.json.tmp and renamed (atomic).
  expect_full_disk("full disk: summary.json", uniaxial, "summary.json.tmp", two_steps);
  expect_full_disk("full disk: fields-00001.vtu", uniaxial, "fields-00001.vtu", two_steps);
  expect_full_disk_hdf5();
  expect_full_disk("full disk: nodes-00001.csv", uniaxial, "nodes-00001.csv",
                   {"Time/Number of steps=2", "Output/Output interval=1", "Output/Write CSV snapshots=true"});
  expect_full_disk("full disk: forces.csv", "prm/cut2d.prm", "forces.csv",
                   {"Geometry/Subdivisions=37, 18", "Time/Number of steps=1", "Output/Output interval=0"});
  std::cout << (failures ? "FAILED" : "all passed") << std::endl;
  return failures ? 1 : 0;
}
