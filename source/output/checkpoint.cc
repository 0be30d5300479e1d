#include <pfem_cut/output/checkpoint.h>

#include <hdf5.h>

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <iomanip>
#include <regex>
#include <sstream>
#include <stdexcept>

namespace pfem_cut
{
  namespace
  {
    /// Raised to 2 when the layout of the file changes.
    constexpr unsigned int format_version = 4;

    template <typename T>
    hid_t
    native_type()
    {
      if constexpr (std::is_same_v<T, double>)
        return H5T_NATIVE_DOUBLE;
      else if constexpr (std::is_same_v<T, unsigned int>)
        return H5T_NATIVE_UINT;
      else
        {
          static_assert(std::is_same_v<T, std::uint64_t>);
          return H5T_NATIVE_UINT64;
        }
    }

    /**
     * A checkpoint file through the HDF5 C API (deal.II's wrappers know
     * neither 64-bit integers nor string datasets). Every value is a dataset
     * named by its path ("mesh/vertices"); arrays of rows are 2D. Serial
     * access (H5P_DEFAULT): the arrays are global, so the file does not
     * depend on how many ranks wrote it.
     */
    class CheckpointFile
    {
    public:
      CheckpointFile(const std::filesystem::path &path, bool create)
        : path(path.string())
      {
        // A file that is not HDF5 is reported by the exception below, not
        // by the library's error stack on stderr.
        H5E_auto2_t report;
        void       *report_data;
        H5Eget_auto2(H5E_DEFAULT, &report, &report_data);
        H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
        id = create ? H5Fcreate(this->path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT) :
                      H5Fopen(this->path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
        H5Eset_auto2(H5E_DEFAULT, report, report_data);
        check(id, create ? "cannot create" : "cannot open");
        link_properties = H5Pcreate(H5P_LINK_CREATE);
        H5Pset_create_intermediate_group(link_properties, 1);
      }
      ~CheckpointFile()
      {
        H5Pclose(link_properties);
        if (id >= 0)
          H5Fclose(id);
      }
      CheckpointFile(const CheckpointFile &) = delete;
      CheckpointFile &operator=(const CheckpointFile &) = delete;

      void
      close()
      {
        const herr_t status = H5Fclose(id);
        id                  = -1;
        check(status, "cannot close");
      }

      /// `data` as rows of `columns` values (1: a 1D dataset).
      template <typename T>
      void
      write(const std::string &name, const std::vector<T> &data, hsize_t columns = 1)
      {
        const hsize_t dims[2] = {data.size() / columns, columns};
        const hid_t   space   = H5Screate_simple(columns == 1 ? 1 : 2, dims, nullptr);
        const hid_t set = H5Dcreate2(id, name.c_str(), native_type<T>(), space, link_properties, H5P_DEFAULT,
                                     H5P_DEFAULT);
        herr_t status = set;
        if (set >= 0 && !data.empty())
          status = H5Dwrite(set, native_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data());
        H5Dclose(set);
        H5Sclose(space);
        check(status, "cannot write " + name + " to");
      }

      template <typename T>
      void
      write_scalar(const std::string &name, T value)
      {
        write(name, std::vector<T>{value});
      }

      void
      write_string(const std::string &name, const std::string &text)
      {
        const hid_t type = H5Tcopy(H5T_C_S1);
        H5Tset_size(type, std::max<std::size_t>(text.size(), 1));
        const hid_t space = H5Screate(H5S_SCALAR);
        const hid_t set   = H5Dcreate2(id, name.c_str(), type, space, link_properties, H5P_DEFAULT, H5P_DEFAULT);
        herr_t      status = set;
        if (set >= 0)
          status = H5Dwrite(set, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, text.empty() ? "" : text.data());
        H5Dclose(set);
        H5Sclose(space);
        H5Tclose(type);
        check(status, "cannot write " + name + " to");
      }

      /// The rows of `columns` values of dataset `name`.
      template <typename T>
      std::vector<T>
      read(const std::string &name, hsize_t columns = 1) const
      {
        const hid_t set   = open(name);
        const hid_t space = H5Dget_space(set);
        hsize_t     dims[2] = {0, 1};
        const int   rank    = H5Sget_simple_extent_dims(space, dims, nullptr);
        H5Sclose(space);
        std::vector<T> data(dims[0] * (rank == 2 ? dims[1] : 1));
        herr_t         status = (rank == 1 && columns == 1) || (rank == 2 && dims[1] == columns) ? 0 : -1;
        if (status >= 0 && !data.empty())
          status = H5Dread(set, native_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data());
        H5Dclose(set);
        check(status, "cannot read " + name + " (" + std::to_string(columns) + " columns) from");
        return data;
      }

      template <typename T>
      T
      read_scalar(const std::string &name) const
      {
        const std::vector<T> v = read<T>(name);
        check(v.size() == 1 ? 0 : -1, name + " is not a single value in");
        return v[0];
      }

      std::string
      read_string(const std::string &name) const
      {
        const hid_t       set  = open(name);
        const hid_t       type = H5Dget_type(set);
        std::vector<char> text(H5Tget_size(type) + 1, '\0');
        const herr_t      status = H5Dread(set, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, text.data());
        H5Tclose(type);
        H5Dclose(set);
        check(status, "cannot read " + name + " from");
        return std::string(text.data());
      }

    private:
      hid_t
      open(const std::string &name) const
      {
        const hid_t set = H5Lexists(id, name.c_str(), H5P_DEFAULT) > 0 ? H5Dopen2(id, name.c_str(), H5P_DEFAULT) : -1;
        check(set, "no dataset " + name + " in");
        return set;
      }
      void
      check(long status, const std::string &what) const
      {
        if (status < 0)
          throw std::runtime_error("checkpoint: " + what + " " + path);
      }

      std::string path;
      hid_t       id = -1, link_properties = -1;
    };

    constexpr unsigned int state_columns = 14;

    /// b̄ᵉ (xx yy zz xy xz yz), J, ξ, ξ̇, σ_y and the model's history: every
    /// member of MaterialState, so that the states come back bit for bit.
    std::vector<double>
    flatten(const std::vector<MaterialState> &states)
    {
      std::vector<double> v;
      v.reserve(states.size() * state_columns);
      for (const MaterialState &s : states)
        {
          for (unsigned int k = 0; k < 6; ++k)
            v.push_back(s.be_bar.access_raw_entry(k));
          v.insert(v.end(), {s.J, s.xi, s.xi_rate, s.yield_stress});
          v.insert(v.end(), s.history, s.history + MaterialState::n_history);
        }
      return v;
    }

    std::vector<MaterialState>
    unflatten(const std::vector<double> &v)
    {
      static_assert(state_columns == 10 + MaterialState::n_history);
      std::vector<MaterialState> states(v.size() / state_columns);
      for (std::size_t i = 0; i < states.size(); ++i)
        {
          const double  *x = &v[i * state_columns];
          MaterialState &s = states[i];
          for (unsigned int k = 0; k < 6; ++k)
            s.be_bar.access_raw_entry(k) = x[k];
          s.J            = x[6];
          s.xi           = x[7];
          s.xi_rate      = x[8];
          s.yield_stress = x[9];
          std::copy(x + 10, x + state_columns, s.history);
        }
      return states;
    }

    std::string
    joined(const std::vector<std::string> &names)
    {
      std::string s;
      for (const auto &n : names)
        s += (s.empty() ? "" : ",") + n;
      return s;
    }

    std::vector<std::string>
    split(const std::string &s)
    {
      std::vector<std::string> names;
      std::istringstream       in(s);
      for (std::string n; std::getline(in, n, ',');)
        names.push_back(n);
      return names;
    }

    template <int dim>
    void
    write_time_loop(CheckpointFile &f, const CheckpointState<dim> &s)
    {
      f.write_scalar("format_version", format_version);
      f.write_scalar("dimension", unsigned(dim));
      f.write_string("parameters", s.parameters);
      f.write_scalar("time_loop/step", s.step);
      f.write_scalar("time_loop/time", s.time);
      f.write_scalar("time_loop/last_dt", s.last_dt);
      f.write_scalar("time_loop/next_dt", s.next_dt);
      f.write_scalar("time_loop/previous_dt", s.previous_dt);
      const RunTotals &t = s.totals;
      f.write("counters/run", std::vector<unsigned int>{t.newton_iterations, t.cut_backs, t.line_search_cuts,
                                                         t.extra_assemblies, t.predictor_resets});
      f.write_scalar("counters/wall_seconds", t.wall_seconds);
      const PfemStatistics &p = s.pfem_statistics;
      f.write("counters/pfem", std::vector<unsigned int>{p.remeshes, p.remeshes_undone, p.particles_inserted,
                                                          p.particles_removed, p.particles_inserted_preserving,
                                                          p.bodies_merged, s.bodies});
      f.write_scalar("counters/pfem_max_measure_change", p.max_measure_change);
      f.write_scalar("counters/pfem_measure_change_sum", p.measure_change_sum);
      f.write("counters/pfem_seconds", std::vector<double>(p.seconds.begin(), p.seconds.end()));
      f.write("counters/layout_predictions", std::vector<unsigned int>(s.layout_predictions.begin(),
                                                                       s.layout_predictions.end()));
      f.write("counters/mechanics_seconds",
              std::vector<double>(s.mechanics_seconds.begin(), s.mechanics_seconds.end()));
      f.write("counters/heat_solves", std::vector<unsigned int>(s.heat_solves.begin(), s.heat_solves.end()));
      f.write("counters/linear_solves", std::vector<unsigned int>(s.linear_solves.begin(), s.linear_solves.end()));
    }

    template <int dim>
    void
    write_configuration(CheckpointFile &f, const CheckpointState<dim> &s)
    {
      std::vector<double> x;
      for (const auto &v : s.mesh.vertices)
        for (unsigned int d = 0; d < dim; ++d)
          x.push_back(v[d]);
      f.write("mesh/vertices", x, dim);
      std::vector<unsigned int> cells, faces, face_ids;
      for (const auto &c : s.mesh.cells)
        cells.insert(cells.end(), c.begin(), c.end());
      for (const auto &face : s.mesh.boundary_faces)
        {
          faces.insert(faces.end(), face.vertices.begin(), face.vertices.end());
          face_ids.push_back(face.id);
        }
      f.write("mesh/cells", cells, dim + 1);
      f.write("mesh/boundary_faces", faces, dim);
      f.write("mesh/boundary_ids", face_ids);
      f.write("material/states", flatten(s.states), state_columns);
      std::vector<double> memos;
      for (const StaticYieldMemo &m : s.yield_memos)
        memos.insert(memos.end(), {m.xi, m.temperature, m.value, m.gamma});
      f.write("material/yield_memos", memos, 4);
      f.write_string("material/state_columns", "be_xx,be_yy,be_zz,be_xy,be_xz,be_yz,J,xi,xi_rate,yield_stress,"
                                               "history_0,history_1,history_2,history_3");
      f.write_string("particles/field_names", joined(s.particles.field_names()));
      f.write("particles/fields", s.particles.values, std::max(1u, s.particles.n_fields()));
      f.write("particles/boundary_tags", s.particles.boundary_tags);
    }

    template <int dim>
    void
    write_output(CheckpointFile &f, const CheckpointState<dim> &s)
    {
      std::vector<double> rows;
      for (const auto &r : s.force_history)
        rows.insert(rows.end(), r.begin(), r.end());
      f.write("output/force_history", rows, 3);
      f.write_scalar("output/max_penetration", s.max_penetration);
      f.write("output/csv_bytes",
              std::vector<std::uint64_t>{std::uint64_t(s.forces_bytes), std::uint64_t(s.statistics_bytes),
                                         std::uint64_t(s.newton_trace_bytes)});
      f.write_string("output/snapshot_series", s.snapshot_series);
    }

    template <int dim>
    void
    read_time_loop(const CheckpointFile &f, CheckpointState<dim> &s)
    {
      s.parameters  = f.read_string("parameters");
      s.step        = f.read_scalar<unsigned int>("time_loop/step");
      s.time        = f.read_scalar<double>("time_loop/time");
      s.last_dt     = f.read_scalar<double>("time_loop/last_dt");
      s.next_dt     = f.read_scalar<double>("time_loop/next_dt");
      s.previous_dt = f.read_scalar<double>("time_loop/previous_dt");
      const auto run = f.read<unsigned int>("counters/run", 1);
      const auto pfem = f.read<unsigned int>("counters/pfem", 1);
      const auto pfem_seconds = f.read<double>("counters/pfem_seconds");
      const auto layout = f.read<unsigned int>("counters/layout_predictions");
      const auto mechanics_seconds = f.read<double>("counters/mechanics_seconds");
      const auto heat = f.read<unsigned int>("counters/heat_solves");
      const auto linear_solves = f.read<unsigned int>("counters/linear_solves");
      if (run.size() != 5 || pfem.size() != 7 || pfem_seconds.size() != 3 || layout.size() != 2 ||
          mechanics_seconds.size() != 3 || heat.size() != 2 || linear_solves.size() != 4)
        throw std::runtime_error("checkpoint: the counters have the wrong size");
      s.totals = RunTotals{s.step, run[0], run[1], run[2], run[3], run[4], f.read_scalar<double>("counters/wall_seconds")};
      s.pfem_statistics = PfemStatistics{pfem[0], pfem[1], pfem[2], pfem[3], pfem[4], pfem[5],
                                         f.read_scalar<double>("counters/pfem_max_measure_change"),
                                         f.read_scalar<double>("counters/pfem_measure_change_sum"),
                                         {{pfem_seconds[0], pfem_seconds[1], pfem_seconds[2]}}};
      s.bodies = pfem[6];
      std::copy(layout.begin(), layout.end(), s.layout_predictions.begin());
      std::copy(mechanics_seconds.begin(), mechanics_seconds.end(), s.mechanics_seconds.begin());
      std::copy(heat.begin(), heat.end(), s.heat_solves.begin());
      std::copy(linear_solves.begin(), linear_solves.end(), s.linear_solves.begin());
    }

    template <int dim>
    void
    read_configuration(const CheckpointFile &f, CheckpointState<dim> &s)
    {
      const std::vector<double> x = f.read<double>("mesh/vertices", dim);
      s.mesh.vertices.resize(x.size() / dim);
      for (std::size_t v = 0; v < s.mesh.vertices.size(); ++v)
        for (unsigned int d = 0; d < dim; ++d)
          s.mesh.vertices[v][d] = x[v * dim + d];
      const std::vector<unsigned int> cells = f.read<unsigned int>("mesh/cells", dim + 1),
                                      faces = f.read<unsigned int>("mesh/boundary_faces", dim),
                                      ids   = f.read<unsigned int>("mesh/boundary_ids");
      s.mesh.cells.resize(cells.size() / (dim + 1));
      for (std::size_t c = 0; c < s.mesh.cells.size(); ++c)
        std::copy_n(cells.begin() + c * (dim + 1), dim + 1, s.mesh.cells[c].begin());
      if (ids.size() * dim != faces.size())
        throw std::runtime_error("checkpoint: boundary faces and ids do not match");
      s.mesh.boundary_faces.resize(ids.size());
      for (std::size_t k = 0; k < ids.size(); ++k)
        {
          std::copy_n(faces.begin() + k * dim, dim, s.mesh.boundary_faces[k].vertices.begin());
          s.mesh.boundary_faces[k].id = types::boundary_id(ids[k]);
        }
      s.states    = unflatten(f.read<double>("material/states", state_columns));
      const std::vector<double> memos = f.read<double>("material/yield_memos", 4);
      s.yield_memos.resize(memos.size() / 4);
      for (std::size_t k = 0; k < s.yield_memos.size(); ++k)
        s.yield_memos[k] = {memos[4 * k], memos[4 * k + 1], memos[4 * k + 2], memos[4 * k + 3]};
      s.particles = ParticleCloud<dim>(split(f.read_string("particles/field_names")));
      s.particles.values        = f.read<double>("particles/fields", std::max(1u, s.particles.n_fields()));
      s.particles.boundary_tags = f.read<std::uint64_t>("particles/boundary_tags");
      s.particles.positions     = s.mesh.vertices;
      if (s.particles.values.size() != s.particles.size() * s.particles.n_fields())
        throw std::runtime_error("checkpoint: the particle fields do not match the vertices");
    }

    template <int dim>
    void
    read_output(const CheckpointFile &f, CheckpointState<dim> &s)
    {
      const std::vector<double> rows = f.read<double>("output/force_history", 3);
      s.force_history.resize(rows.size() / 3);
      for (std::size_t k = 0; k < s.force_history.size(); ++k)
        std::copy_n(rows.begin() + 3 * k, 3, s.force_history[k].begin());
      s.max_penetration = f.read_scalar<double>("output/max_penetration");
      const std::vector<std::uint64_t> bytes = f.read<std::uint64_t>("output/csv_bytes");
      if (bytes.size() != 3)
        throw std::runtime_error("checkpoint: output/csv_bytes needs three values");
      s.forces_bytes       = bytes[0];
      s.statistics_bytes   = bytes[1];
      s.newton_trace_bytes = bytes[2];
      s.snapshot_series    = f.read_string("output/snapshot_series");
    }

    void
    sync(const std::filesystem::path &path)
    {
      const int fd = ::open(path.c_str(), O_RDONLY);
      if (fd < 0 || ::fsync(fd) != 0)
        {
          if (fd >= 0)
            ::close(fd);
          throw std::runtime_error("checkpoint: cannot fsync " + path.string());
        }
      ::close(fd);
    }

    const std::regex checkpoint_name(R"(checkpoint-([0-9]{5,})\.h5)");
    const std::regex unfinished_name(R"(checkpoint-[0-9]{5,}\.h5\.tmp)");

    std::filesystem::path
    checkpoint_path(const std::filesystem::path &directory, unsigned int step)
    {
      std::ostringstream name;
      name << "checkpoint-" << std::setw(5) << std::setfill('0') << step << ".h5";
      return directory / name.str();
    }

    /// Every checkpoint but the two newest, and unfinished files.
    void
    prune(const std::filesystem::path &directory)
    {
      const std::vector<std::filesystem::path> all = checkpoints_in(directory);
      for (std::size_t k = 2; k < all.size(); ++k)
        std::filesystem::remove(all[k]);
      for (const auto &entry : std::filesystem::directory_iterator(directory))
        if (std::regex_match(entry.path().filename().string(), unfinished_name))
          std::filesystem::remove(entry.path());
    }
  } // namespace

  template <int dim>
  std::filesystem::path
  write_checkpoint(const CheckpointState<dim> &state, const std::filesystem::path &directory)
  {
    const std::filesystem::path file = checkpoint_path(directory, state.step);
    const std::filesystem::path tmp  = file.string() + ".tmp";
    {
      CheckpointFile f(tmp, true);
      write_time_loop(f, state);
      write_configuration(f, state);
      write_output(f, state);
      f.close();
    }
    // Data on disk before the name: a crash leaves the old checkpoints or
    // the complete new one, never a partial file under a checkpoint's name.
    sync(tmp);
    std::filesystem::rename(tmp, file);
    sync(directory);
    prune(directory);
    return file;
  }

  template <int dim>
  CheckpointState<dim>
  read_checkpoint(const std::filesystem::path &file)
  {
    const CheckpointFile f(file, false);
    if (f.read_scalar<unsigned int>("format_version") != format_version)
      throw std::runtime_error("checkpoint: " + file.string() + " has another format version");
    if (f.read_scalar<unsigned int>("dimension") != dim)
      throw std::runtime_error("checkpoint: " + file.string() + " is not of a " + std::to_string(dim) + "D run");
    CheckpointState<dim> state;
    read_time_loop(f, state);
    read_configuration(f, state);
    read_output(f, state);
    return state;
  }

  CheckpointHeader
  read_checkpoint_header(const std::filesystem::path &file)
  {
    const CheckpointFile f(file, false);
    if (f.read_scalar<unsigned int>("format_version") != format_version)
      throw std::runtime_error("checkpoint: " + file.string() + " has another format version");
    return {f.read_scalar<unsigned int>("dimension"), f.read_scalar<unsigned int>("time_loop/step"),
            f.read_string("parameters")};
  }

  std::vector<std::filesystem::path>
  checkpoints_in(const std::filesystem::path &directory)
  {
    std::vector<std::pair<unsigned long, std::filesystem::path>> found;
    if (std::filesystem::is_directory(directory))
      for (const auto &entry : std::filesystem::directory_iterator(directory))
        {
          std::smatch      m;
          const std::string name = entry.path().filename().string();
          if (entry.is_regular_file() && std::regex_match(name, m, checkpoint_name))
            found.emplace_back(std::stoul(m[1].str()), entry.path());
        }
    std::sort(found.begin(), found.end(), [](const auto &a, const auto &b) { return a.first > b.first; });
    std::vector<std::filesystem::path> paths;
    for (const auto &f : found)
      paths.push_back(f.second);
    return paths;
  }

  unsigned int
  remove_checkpoints(const std::filesystem::path &directory)
  {
    unsigned int removed = 0;
    for (const auto &path : checkpoints_in(directory))
      removed += std::filesystem::remove(path);
    for (const auto &entry : std::filesystem::directory_iterator(directory))
      if (std::regex_match(entry.path().filename().string(), unfinished_name))
        removed += std::filesystem::remove(entry.path());
    return removed;
  }

  unsigned int
  remove_snapshots_after(const std::filesystem::path &directory, unsigned int step)
  {
    static const std::regex snapshot(R"((fields|cells|nodes|tool)-([0-9]{5,})\.(vtu|csv|h5))");
    std::vector<std::filesystem::path> later;
    for (const auto &entry : std::filesystem::directory_iterator(directory))
      {
        std::smatch       m;
        const std::string name = entry.path().filename().string();
        if (entry.is_regular_file() && std::regex_match(name, m, snapshot) && std::stoul(m[2].str()) > step)
          later.push_back(entry.path());
      }
    unsigned int removed = 0;
    for (const auto &path : later)
      removed += std::filesystem::remove(path);
    return removed;
  }

  template <int dim>
  void
  rebuild_triangulation(const SimplexMesh<dim> &mesh, Triangulation<dim> &tria)
  {
    std::vector<CellData<dim>> cells(mesh.cells.size());
    for (std::size_t c = 0; c < cells.size(); ++c)
      cells[c].vertices.assign(mesh.cells[c].begin(), mesh.cells[c].end());
    const SubCellData subcell = boundary_subcell_data(mesh);
    tria.clear();
    tria.create_triangulation(mesh.vertices, cells, subcell);
    // The numbering of everything that follows (DoFs, material points,
    // particles) hangs on the cell order and the vertices within a cell.
    bool same = tria.n_active_cells() == mesh.cells.size() && tria.n_vertices() == mesh.vertices.size();
    for (const auto &cell : tria.active_cell_iterators())
      for (unsigned int k = 0; same && k <= dim; ++k)
        same = cell->vertex_index(k) == mesh.cells[cell->active_cell_index()][k];
    if (!same)
      throw std::runtime_error("checkpoint: deal.II did not keep the order of the stored cells");
  }

  template std::filesystem::path write_checkpoint(const CheckpointState<2> &, const std::filesystem::path &);
  template std::filesystem::path write_checkpoint(const CheckpointState<3> &, const std::filesystem::path &);
  template CheckpointState<2>    read_checkpoint(const std::filesystem::path &);
  template CheckpointState<3>    read_checkpoint(const std::filesystem::path &);
  template void                  rebuild_triangulation(const SimplexMesh<2> &, Triangulation<2> &);
  template void                  rebuild_triangulation(const SimplexMesh<3> &, Triangulation<3> &);
} // namespace pfem_cut
