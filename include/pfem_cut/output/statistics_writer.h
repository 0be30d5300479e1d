#pragma once

#include <deal.II/grid/tria.h>

#include <pfem_cut/mechanics/mixed_mechanics.h>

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
    /// Writes the header.
    StatisticsWriter(const std::filesystem::path &file, const std::vector<unsigned int> &reaction_ids,
                     double force_scale);
    void write_row(unsigned int step, double time, unsigned int newton_iterations, const Triangulation<dim> &tria,
                   const MixedMechanics<dim> &mechanics, double validation_value);

  private:
    std::vector<unsigned int> reaction_ids;
    double                    force_scale;
    std::filesystem::path     path;
    std::ofstream             file;
  };
} // namespace pfem_cut
