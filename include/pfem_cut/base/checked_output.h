#pragma once

#include <filesystem>
#include <fstream>
#include <functional>
#include <ostream>
#include <stdexcept>
#include <string>

namespace pfem_cut
{
  /**
   * Output that fails loudly: a folder that cannot be written, a full disk
   * or a failing HDF5 call ends the run with one line naming the file, and
   * an incomplete regular file is removed rather than left behind looking
   * valid (a device or the target of a link is never removed).
   */

  /// A failed write after which a library cannot shut down cleanly: HDF5
  /// 1.10 crashes closing a file whose write failed (at the latest in
  /// MPI_Finalize), so main_program() reports this error and ends the
  /// process at once, with exit code 1.
  class UnrecoverableWriteError : public std::runtime_error
  {
  public:
    using std::runtime_error::runtime_error;
  };

  /// Throws InputError naming Output/Output directory unless `directory` is,
  /// or can be created as, a folder this process can write in. Leaves no
  /// trace: the test creates a probe folder and removes it again.
  void check_output_directory(const std::string &directory);

  /// Flushes `stream`; if it has failed (e.g. the disk is full), removes
  /// `file` (a regular file) and throws std::runtime_error "cannot write FILE: reason".
  void require_written(std::ostream &stream, const std::filesystem::path &file);

  /// Closes `stream`; if opening, writing or closing failed, removes `file`
  /// and throws as require_written().
  void close_written(std::ofstream &stream, const std::filesystem::path &file);

  /// Writes `file` with `write` and closes it; if `write` throws (deal.II's
  /// writers throw ExcIO on a failed stream) or the stream fails, removes
  /// `file` and throws as require_written().
  void write_file_checked(const std::filesystem::path &file, const std::function<void(std::ostream &)> &write);

  /// Runs `write`, which writes `file` through HDF5, with HDF5's error report
  /// captured instead of printed (HDF5 would print a many-line stack to
  /// stderr, the MPI-IO layer its own lines, and deal.II's HDF5 wrapper does
  /// not check every return code).
  /// If HDF5 reports an error or `write` throws, removes `file` and throws
  /// UnrecoverableWriteError "cannot write FILE: HDF5's innermost message".
  void write_hdf5_checked(const std::filesystem::path &file, const std::function<void()> &write);
} // namespace pfem_cut
