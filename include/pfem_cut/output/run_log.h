#pragma once

#include <filesystem>
#include <fstream>
#include <string>

namespace pfem_cut
{
  /// The run's log: log.txt in the output folder, and the terminal unless
  /// the run is quiet (Output/Quiet).
  class RunLog
  {
  public:
    explicit RunLog(bool quiet);
    /// Starts log.txt (the lines before go to the terminal only), or
    /// appends to it (a run continued from a checkpoint).
    void open(const std::filesystem::path &file, bool append = false);
    void operator()(const std::string &line) const;

  private:
    bool                  quiet;
    std::filesystem::path path;
    mutable std::ofstream file;
  };

  /**
   * Snapshots of an earlier run into the same folder would mix with this
   * run's (a longer earlier run leaves its last steps behind, and a script
   * that globs cells-*.csv reads them): removes the files the program writes
   * per step, and its collections (fields.pvd/xdmf, tool.pvd, forces.h5,
   * newton_trace.csv).
   * Nothing else in the folder is touched. Returns the number removed.
   */
  unsigned int remove_stale_snapshots(const std::filesystem::path &directory);
} // namespace pfem_cut
