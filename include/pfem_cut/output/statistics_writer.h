#pragma once

#include <deal.II/grid/tria.h>

#include <pfem_cut/mechanics/mixed_mechanics.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <vector>

namespace pfem_cut
{
  /// statistics.csv: per accepted step the time, Newton iterations, mesh
  /// size, the reactions of the boundary ids `reaction_ids` (× the 2D
  /// thickness) and the validation value.
  template <int dim>
  class StatisticsWriter
  {
  public:
    /// Writes the header; `continue_at` > 0: continues the file of a
    /// checkpoint with that many bytes instead (open_csv()).
    StatisticsWriter(const std::filesystem::path &file, const std::vector<unsigned int> &reaction_ids,
                     double force_scale, std::uintmax_t continue_at = 0);
    /// One row, flushed: after a kill the file ends with whole rows up to
    /// the last step but one at least.
    void write_row(unsigned int step, double time, unsigned int newton_iterations, const Triangulation<dim> &tria,
                   const MixedMechanics<dim> &mechanics, double validation_value);
    /// Bytes written so far.
    std::uintmax_t bytes() { return std::uintmax_t(file.tellp()); }

  private:
    std::vector<unsigned int> reaction_ids;
    double                    force_scale;
    std::filesystem::path     path;
    std::ofstream             file;
  };
} // namespace pfem_cut
