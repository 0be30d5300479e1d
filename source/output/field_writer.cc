#include <pfem_cut/output/field_writer.h>
#include <pfem_cut/base/checked_output.h>
#include <pfem_cut/output/scene_quantities.h>

#include <boost/archive/text_iarchive.hpp>
#include <boost/archive/text_oarchive.hpp>
#include <boost/serialization/map.hpp>
#include <boost/serialization/string.hpp>
#include <boost/serialization/utility.hpp>
#include <boost/serialization/vector.hpp>

#include <fstream>
#include <iomanip>
#include <sstream>

namespace pfem_cut
{
  template <int dim>
  FieldWriter<dim>::FieldWriter(const RunParameters               &parameters,
                                const Triangulation<dim>          &tria,
                                const MixedMechanics<dim>         &mechanics,
                                const StaggeredThermal<dim>       &thermal,
                                const ConstitutiveModel           &model,
                                const std::vector<Tensor<1, dim>> &displacement,
                                const RigidTool<dim>              *tool)
    : parameters(parameters)
    , directory(parameters.output_directory)
    , tria(tria)
    , mechanics(mechanics)
    , thermal(thermal)
    , model(model)
    , displacement(displacement)
    , tool(tool)
  {
    if (tool)
      tool_output = std::make_unique<ToolOutput<dim>>(*tool, directory.string());
  }

  template <int dim>
  void
  FieldWriter<dim>::write(unsigned int step, double time, double dt)
  {
    if (!parameters.write_vtu && !parameters.write_csv && !parameters.write_hdf5 && !tool_output)
      return;
    const CellFields  cells = cell_fields();
    const NodalFields nodes = nodal_fields(dt);
    DataOut<dim>      data_out;
    build_patches(data_out, cells, nodes);

    snapshot_steps.push_back(step);
    std::ostringstream number;
    number << std::setw(5) << std::setfill('0') << step;
    if (parameters.write_vtu)
      write_vtu(data_out, number.str(), time);
    if (parameters.write_hdf5)
      write_hdf5(data_out, number.str(), time);
    if (tool_output)
      write_tool(step, number.str(), time);
    if (parameters.write_csv)
      write_csv(number.str(), cells);
  }

  template <int dim>
  std::string
  FieldWriter<dim>::series() const
  {
    // A text archive writes doubles with 17 digits: the times come back
    // exactly, and so do the rewritten collection files.
    std::ostringstream            text;
    boost::archive::text_oarchive archive(text);
    std::vector<std::pair<double, std::string>> tool_records;
    if (tool_output)
      tool_records = tool_output->series();
    archive << snapshot_steps << pvd_records << xdmf_entries << tool_records;
    return text.str();
  }

  template <int dim>
  void
  FieldWriter<dim>::restore_series(const std::string &text)
  {
    std::istringstream                          in(text);
    boost::archive::text_iarchive               archive(in);
    std::vector<std::pair<double, std::string>> tool_records;
    archive >> snapshot_steps >> pvd_records >> xdmf_entries >> tool_records;
    if (tool_output)
      tool_output->restore_series(std::move(tool_records));
  }

  template <int dim>
  typename FieldWriter<dim>::CellFields
  FieldWriter<dim>::cell_fields() const
  {
    const unsigned int nc = tria.n_active_cells(), nq = mechanics.n_q_points();
    const auto        &states = mechanics.states();
    CellFields         cells{dealii::Vector<float>(nc), dealii::Vector<float>(nc), dealii::Vector<float>(nc)};
    for (unsigned int c = 0; c < nc; ++c)
      {
        for (unsigned int q = 0; q < nq; ++q)
          {
            const MaterialState &s = states[c * nq + q];
            cells.xi(c) += s.xi / nq;
            cells.xi_rate(c) += s.xi_rate / nq;
          }
        cells.von_mises(c) = cell_von_mises(model, &states[c * nq], nq);
      }
    return cells;
  }

  template <int dim>
  typename FieldWriter<dim>::NodalFields
  FieldWriter<dim>::nodal_fields(double dt) const
  {
    // Nodal fields through the vertex→dof table.
    const auto &vd = mechanics.vertex_dofs();
    NodalFields nodes{dealii::Vector<double>(mechanics.n_dofs()), dealii::Vector<double>(mechanics.n_dofs())};
    for (unsigned int v = 0; v < vd.size(); ++v)
      {
        for (unsigned int d = 0; d < dim; ++d)
          {
            nodes.solution(vd[v][d]) = displacement[v][d];
            nodes.velocity(vd[v][d]) = dt > 0 ? mechanics.vertex_increment()[v][d] / dt : 0.0;
          }
        nodes.solution(vd[v][dim]) = mechanics.vertex_pressure()[v];
        nodes.velocity(vd[v][dim]) = mechanics.vertex_boundary_measure()[v] > 0 ? 1.0 : 0.0;
      }
    return nodes;
  }

  template <int dim>
  void
  FieldWriter<dim>::build_patches(DataOut<dim> &data_out, const CellFields &cells, const NodalFields &nodes) const
  {
    std::vector<std::string> names(dim, "displacement");
    names.push_back("kirchhoff_pressure");
    std::vector<DataComponentInterpretation::DataComponentInterpretation> interp(
      dim, DataComponentInterpretation::component_is_part_of_vector);
    interp.push_back(DataComponentInterpretation::component_is_scalar);

    data_out.attach_dof_handler(mechanics.get_dof_handler());
    data_out.add_data_vector(nodes.solution, names, DataOut<dim>::type_dof_data, interp);
    data_out.add_data_vector(cells.xi, "equivalent_plastic_strain");
    data_out.add_data_vector(cells.xi_rate, "equivalent_plastic_strain_rate");
    data_out.add_data_vector(cells.von_mises, "von_mises");
    // Nodal velocity Δu/Δt and the boundary flag of the particles.
    std::vector<std::string> vnames(dim, "velocity");
    vnames.push_back("boundary_particle");
    data_out.add_data_vector(nodes.velocity, vnames, DataOut<dim>::type_dof_data, interp);
    thermal.add_output(data_out);
    data_out.build_patches(mechanics.get_mapping(), 1);
  }

  template <int dim>
  void
  FieldWriter<dim>::write_vtu(const DataOut<dim> &data_out, const std::string &number, double time)
  {
    const std::string name = "fields-" + number + ".vtu";
    write_file_checked(directory / name, [&](std::ostream &f) { data_out.write_vtu(f); });
    // The time series lists the VTU files only: without them there is none.
    pvd_records.emplace_back(time, name);
    write_file_checked(directory / "fields.pvd",
                       [&](std::ostream &pvd) { DataOutBase::write_pvd_record(pvd, pvd_records); });
  }

  template <int dim>
  void
  FieldWriter<dim>::write_hdf5(const DataOut<dim> &data_out, const std::string &number, double time)
  {
    // HDF5 heavy data + one XDMF index that ParaView opens as a series.
    const std::string          h5  = "fields-" + number + ".h5";
    const std::string          dir = parameters.output_directory;
    DataOutBase::DataOutFilter filter(DataOutBase::DataOutFilterFlags(true, true));
    data_out.write_filtered_data(filter);
    write_hdf5_checked(dir + "/" + h5,
                       [&]() { data_out.write_hdf5_parallel(filter, dir + "/" + h5, MPI_COMM_SELF); });
    xdmf_entries.push_back(data_out.create_xdmf_entry(filter, h5, time, MPI_COMM_SELF));
    data_out.write_xdmf_file(xdmf_entries, dir + "/fields.xdmf", MPI_COMM_SELF);
  }

  template <int dim>
  void
  FieldWriter<dim>::write_tool(unsigned int step, const std::string &number, double time)
  {
    tool_output->write(step, time);
    std::ofstream t(directory / ("tool-" + number + ".csv"));
    t << "x,y\n" << std::setprecision(9);
    for (const auto &x : tool->outline(time))
      t << x[0] << "," << x[1] << "\n";
    close_written(t, directory / ("tool-" + number + ".csv"));
  }

  template <int dim>
  void
  FieldWriter<dim>::write_csv(const std::string &number, const CellFields &cells) const
  {
    // Plain-text snapshot for contrib/plot_field.py: nodes, then cells.
    std::ofstream nodes(directory / ("nodes-" + number + ".csv"));
    nodes << (dim == 2 ? "x,y,ux,uy" : "x,y,z,ux,uy,uz") << ",pressure,boundary"
          << (thermal.enabled() ? ",temperature" : "") << "\n"
          << std::setprecision(9);
    const auto &vertices = tria.get_vertices();
    for (unsigned int v = 0; v < vertices.size(); ++v)
      {
        for (unsigned int d = 0; d < dim; ++d)
          nodes << vertices[v][d] << ",";
        for (unsigned int d = 0; d < dim; ++d)
          nodes << displacement[v][d] << ",";
        nodes << mechanics.vertex_pressure()[v] << "," << (mechanics.vertex_boundary_measure()[v] > 0);
        if (thermal.enabled())
          nodes << "," << thermal.vertex_temperature()[v];
        nodes << "\n";
      }
    close_written(nodes, directory / ("nodes-" + number + ".csv"));
    std::ofstream cells_file(directory / ("cells-" + number + ".csv"));
    cells_file << (dim == 2 ? "v0,v1,v2" : "v0,v1,v2,v3")
               << ",equivalent_plastic_strain,equivalent_plastic_strain_rate,von_mises\n";
    for (const auto &cell : tria.active_cell_iterators())
      {
        for (const unsigned int v : cell->vertex_indices())
          cells_file << cell->vertex_index(v) << ",";
        const unsigned int c = cell->active_cell_index();
        cells_file << cells.xi(c) << "," << cells.xi_rate(c) << "," << cells.von_mises(c) << "\n";
      }
    close_written(cells_file, directory / ("cells-" + number + ".csv"));
  }

  template class FieldWriter<2>;
  template class FieldWriter<3>;
} // namespace pfem_cut
