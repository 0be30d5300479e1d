#pragma once

#include <cstdint>
#include <filesystem>
#include <fstream>

namespace pfem_cut
{
  /**
   * Opens a CSV file that a run writes row by row (forces.csv,
   * statistics.csv). `keep_bytes` = 0: a new file, for the caller to write
   * the header. Otherwise the run continues from a checkpoint: the first
   * `keep_bytes` bytes (the header and the rows up to the checkpoint's step)
   * are kept, whatever a killed run wrote after them is cut off, and rows
   * are appended. Throws if the file is shorter than that.
   */
  std::ofstream open_csv(const std::filesystem::path &file, std::uintmax_t keep_bytes);
} // namespace pfem_cut
