#pragma once

#include <pfem_cut/contact/penalty_contact.h>
#include <pfem_cut/contact/rigid_tool.h>

#include <array>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <vector>

namespace pfem_cut
{
  /// The rest of a forces.csv row: what the time loop knows of the step.
  struct ForceRowContext
  {
    unsigned int step = 0, newton_iterations = 0, n_nodes = 0, n_cells = 0;
    double       time = 0, dt = 0, max_temperature = 0;
    /// Vertices held by self-contact (2D: the workpiece on its own surface).
    unsigned int self_contact_nodes = 0;
  };

  /// Mean and standard deviation of a force over the steady part of a cut.
  struct SteadyForce
  {
    double mean = 0, std = 0;
  };

  /**
   * The tool forces of a cutting run: forces.csv (one row per accepted
   * step), forces.h5 (the same history as HDF5 datasets) and the
   * steady-state statistics of summary.json.
   */
  template <int dim>
  class ForceHistory
  {
  public:
    /// Writes the forces.csv header into `directory`. `force_scale`
    /// multiplies the contact forces (the 2D thickness, 1 in 3D).
    /// `continue_at` > 0: continues the forces.csv of a checkpoint with
    /// that many bytes instead (open_csv(); the rows come from restore()).
    ForceHistory(const std::filesystem::path &directory, const RigidTool<dim> &tool,
                 const PenaltyContact<dim> &contact, double force_scale, std::uintmax_t continue_at = 0);

    /// Records the contact forces of the step just accepted.
    void write_row(const ForceRowContext &step);
    /// forces.h5: tool displacement, cutting force and feed force.
    void write_hdf5(const std::filesystem::path &file) const;

    bool   empty() const { return history.empty(); }
    /// Tool travel at the last row [m].
    double travel() const { return history.back()[0]; }
    double max_penetration() const { return max_depth; }
    /// Over the last third of the tool travel; `cutting` or else the feed force.
    SteadyForce steady(bool cutting) const;

    /// (tool displacement, cutting force, feed force) of every row so far.
    const std::vector<std::array<double, 3>> &rows() const { return history; }
    /// Bytes of forces.csv so far (every row is flushed).
    std::uintmax_t bytes() { return std::uintmax_t(file.tellp()); }
    /// The rows of a checkpoint (rows(), max_penetration()).
    void restore(std::vector<std::array<double, 3>> rows, double max_penetration);

  private:
    const RigidTool<dim>      &tool;
    const PenaltyContact<dim> &contact;
    double                     force_scale;
    std::filesystem::path      path;
    std::ofstream              file;
    /// (tool displacement, cutting force, feed force) per step [m, N, N].
    std::vector<std::array<double, 3>> history;
    double                             max_depth = 0;
  };
} // namespace pfem_cut
