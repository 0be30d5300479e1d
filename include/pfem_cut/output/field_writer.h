#pragma once

#include <deal.II/base/data_out_base.h>
#include <deal.II/grid/tria.h>
#include <deal.II/lac/vector.h>
#include <deal.II/numerics/data_out.h>

#include <pfem_cut/constitutive/constitutive_model.h>
#include <pfem_cut/contact/rigid_tool.h>
#include <pfem_cut/core/run_parameters.h>
#include <pfem_cut/mechanics/mixed_mechanics.h>
#include <pfem_cut/thermal/staggered_thermal.h>

#include <filesystem>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace pfem_cut
{
  /**
   * The field snapshots of a run, in the formats the Output subsection
   * switches on:
   *  - fields-NNNNN.vtu and their time series fields.pvd (Write VTU),
   *  - fields-NNNNN.h5 and their index fields.xdmf (Write HDF5),
   *  - nodes-NNNNN.csv and cells-NNNNN.csv for the plot scripts (Write CSV),
   *  - the tool outline, tool-NNNNN.vtu/.csv and tool.pvd (with a tool).
   * Nodal fields: displacement, Kirchhoff pressure, velocity Δu/Δt, the
   * boundary flag of the particles, the temperature; cell fields: averages
   * over the quadrature points of ξ, ξ̇ and the von Mises stress.
   */
  template <int dim>
  class FieldWriter
  {
  public:
    FieldWriter(const RunParameters               &parameters,
                const Triangulation<dim>          &tria,
                const MixedMechanics<dim>         &mechanics,
                const StaggeredThermal<dim>       &thermal,
                const ConstitutiveModel           &model,
                const std::vector<Tensor<1, dim>> &displacement,
                const RigidTool<dim>              *tool);

    /// The snapshot of step `step` at `time`; `dt` is the last step's Δt
    /// (the velocity is 0 where it is 0).
    void write(unsigned int step, double time, double dt);

    /// The snapshot series so far (fields.pvd, fields.xdmf, tool.pvd and the
    /// steps written) as text, for a checkpoint.
    std::string series() const;
    /// Continues the series of series(): the next write() rewrites the
    /// collection files with the earlier entries.
    void restore_series(const std::string &text);
    /// The step of the last snapshot (0 if none yet).
    unsigned int last_snapshot() const { return snapshot_steps.empty() ? 0 : snapshot_steps.back(); }

  private:
    struct CellFields
    {
      dealii::Vector<float> xi, xi_rate, von_mises;
    };
    struct NodalFields
    {
      dealii::Vector<double> solution, velocity;
    };

    CellFields  cell_fields() const;
    NodalFields nodal_fields(double dt) const;
    void        build_patches(DataOut<dim> &data_out, const CellFields &cells, const NodalFields &nodes) const;
    void        write_vtu(const DataOut<dim> &data_out, const std::string &number, double time);
    void        write_hdf5(const DataOut<dim> &data_out, const std::string &number, double time);
    void        write_tool(unsigned int step, const std::string &number, double time);
    void        write_csv(const std::string &number, const CellFields &cells) const;

    const RunParameters               &parameters;
    const std::filesystem::path        directory;
    const Triangulation<dim>          &tria;
    const MixedMechanics<dim>         &mechanics;
    const StaggeredThermal<dim>       &thermal;
    const ConstitutiveModel           &model;
    const std::vector<Tensor<1, dim>> &displacement;
    const RigidTool<dim>              *tool;
    std::unique_ptr<ToolOutput<dim>>   tool_output;

    std::vector<std::pair<double, std::string>> pvd_records;
    std::vector<XDMFEntry>                      xdmf_entries;
    std::vector<unsigned int>                   snapshot_steps;
  };
} // namespace pfem_cut
