#include <pfem_cut/output/csv_file.h>
#include <pfem_cut/output/force_history.h>
#include <pfem_cut/base/checked_output.h>

#include <deal.II/base/hdf5.h>

#include <algorithm>
#include <cmath>
#include <iomanip>

namespace pfem_cut
{
  template <int dim>
  ForceHistory<dim>::ForceHistory(const std::filesystem::path &directory,
                                  const RigidTool<dim>        &tool,
                                  const PenaltyContact<dim>   &contact,
                                  double                       force_scale,
                                  std::uintmax_t               continue_at)
    : tool(tool)
    , contact(contact)
    , force_scale(force_scale)
    , path(directory / "forces.csv")
    , file(open_csv(path, continue_at))
  {
    if (continue_at == 0)
      file << "step,time,tool_displacement,cutting_force,feed_force,newton_iterations,n_nodes,n_cells,"
              "dt,max_penetration,active_contact_nodes,max_temperature,self_contact_nodes\n";
  }

  template <int dim>
  void
  ForceHistory<dim>::restore(std::vector<std::array<double, 3>> rows, double max_penetration)
  {
    history   = std::move(rows);
    max_depth = max_penetration;
  }

  template <int dim>
  void
  ForceHistory<dim>::write_row(const ForceRowContext &s)
  {
    const double travel = tool.velocity().norm() * s.time;
    const double fc = contact.cutting_force(force_scale), ff = contact.feed_force(force_scale);
    const auto  &rec = contact.record();
    history.push_back({{travel, fc, ff}});
    max_depth = std::max(max_depth, rec.max_penetration);
    file << s.step << "," << std::setprecision(10) << std::scientific << s.time << "," << travel << "," << fc << ","
         << ff << "," << s.newton_iterations << "," << s.n_nodes << "," << s.n_cells << "," << s.dt << ","
         << rec.max_penetration << "," << rec.n_active << "," << s.max_temperature << "," << s.self_contact_nodes
         << std::endl;
    require_written(file, path);
  }

  template <int dim>
  void
  ForceHistory<dim>::write_hdf5(const std::filesystem::path &path) const
  {
    // A run without steps has no history: HDF5 cannot write empty datasets.
    if (history.empty())
      return;
    write_hdf5_checked(path, [&]() {
      HDF5::File          h5(path.string(), HDF5::File::FileAccessMode::create, MPI_COMM_SELF);
      std::vector<double> d, fc, ff;
      for (const auto &f : history)
        d.push_back(f[0]), fc.push_back(f[1]), ff.push_back(f[2]);
      h5.write_dataset("tool_displacement", d);
      h5.write_dataset("cutting_force", fc);
      h5.write_dataset("feed_force", ff);
    });
  }

  template <int dim>
  SteadyForce
  ForceHistory<dim>::steady(bool cutting) const
  {
    const unsigned int k   = cutting ? 1 : 2;
    const double       end = travel();
    double             sum = 0, sum2 = 0;
    unsigned int       n = 0;
    for (const auto &f : history)
      if (f[0] >= 2.0 / 3.0 * end)
        sum += f[k], sum2 += f[k] * f[k], ++n;
    const double mean = sum / std::max(n, 1u);
    return {mean, std::sqrt(std::max(sum2 / std::max(n, 1u) - mean * mean, 0.0))};
  }

  template class ForceHistory<2>;
  template class ForceHistory<3>;
} // namespace pfem_cut
