#pragma once

#include <pfem_cut/base/newton_report.h>

#include <cstdint>
#include <filesystem>
#include <fstream>

namespace pfem_cut
{
  /**
   * newton_trace.csv (Output/Write Newton trace): one row per assembled
   * Newton iterate of every attempt of every step, the failed attempts that
   * led to a Δt cut-back included. Says where a slow or failed step spends
   * its iterations: the residual and its parts, the line-search step length,
   * and the node with the largest out-of-balance force.
   */
  class NewtonTrace
  {
  public:
    /// Writes the header; `continue_at` > 0: continues the file of a
    /// checkpoint with that many bytes instead (open_csv()).
    NewtonTrace(const std::filesystem::path &file, std::uintmax_t continue_at = 0);
    /// The rows of one attempt at step `step` with time step `dt`;
    /// `attempt` counts the attempts at that step from 1.
    void write_attempt(unsigned int step, unsigned int attempt, double dt, const NewtonReport &report);
    /// Bytes written so far.
    std::uintmax_t bytes() { return std::uintmax_t(file.tellp()); }

  private:
    std::ofstream file;
  };
} // namespace pfem_cut
