#include <pfem_cut/output/csv_file.h>
#include <pfem_cut/output/statistics_writer.h>
#include <pfem_cut/base/checked_output.h>
#include <pfem_cut/geometry/simplex_mesh.h>

#include <iomanip>

namespace pfem_cut
{
  template <int dim>
  StatisticsWriter<dim>::StatisticsWriter(const std::filesystem::path     &path,
                                          const std::vector<unsigned int> &reaction_ids,
                                          double                           force_scale,
                                          std::uintmax_t                   continue_at)
    : reaction_ids(reaction_ids)
    , force_scale(force_scale)
    , path(path)
    , file(open_csv(path, continue_at))
  {
    if (continue_at > 0)
      return;
    file << "step,time,newton_iterations,n_nodes,n_cells,measure";
    for (const unsigned int id : reaction_ids)
      for (unsigned int d = 0; d < dim; ++d)
        file << ",reaction_" << id << "_" << "xyz"[d];
    file << ",validation_value\n";
  }

  template <int dim>
  void
  StatisticsWriter<dim>::write_row(unsigned int               step,
                                   double                     time,
                                   unsigned int               newton_iterations,
                                   const Triangulation<dim>  &tria,
                                   const MixedMechanics<dim> &mechanics,
                                   double                     validation_value)
  {
    file << step << "," << std::setprecision(10) << std::scientific << time << "," << newton_iterations << ","
         << tria.n_vertices() << "," << tria.n_active_cells() << "," << triangulation_measure(tria);
    for (const unsigned int id : reaction_ids)
      {
        const Tensor<1, dim> r = mechanics.reaction(id) * force_scale;
        for (unsigned int d = 0; d < dim; ++d)
          file << "," << r[d];
      }
    file << "," << validation_value << std::endl;
    require_written(file, path);
  }

  template class StatisticsWriter<2>;
  template class StatisticsWriter<3>;
} // namespace pfem_cut
