#include <deal.II/base/exceptions.h>

#include <pfem_cut/pfem/particle_cloud_io.h>

#include <fstream>
#include <iomanip>
#include <sstream>

namespace pfem_cut
{
  template <int dim>
  void
  write_particle_cloud(const std::string                        &path,
                       const ParticleCloud<dim>                 &cloud,
                       const std::map<std::string, std::string> &context)
  {
    std::ofstream out(path);
    out << std::setprecision(17);
    for (const auto &[key, value] : context)
      out << "# " << key << ": " << value << '\n';
    out << "# fields:";
    for (const auto &name : cloud.field_names())
      out << ' ' << name;
    out << "\nparticles " << cloud.size() << '\n';
    for (unsigned int p = 0; p < cloud.size(); ++p)
      {
        for (unsigned int d = 0; d < dim; ++d)
          out << cloud.positions[p][d] << ' ';
        out << (cloud.boundary_tags.empty() ? 0 : cloud.boundary_tags[p]);
        for (unsigned int f = 0; f < cloud.n_fields(); ++f)
          out << ' ' << cloud.field(p, f);
        out << '\n';
      }
    out << "previous_cells " << cloud.previous_cells.size() / (dim + 1) << '\n';
    for (std::size_t k = 0; k < cloud.previous_cells.size(); ++k)
      out << cloud.previous_cells[k] << ((k + 1) % (dim + 1) == 0 ? '\n' : ' ');
    out.close();
    AssertThrow(out, ExcMessage("cannot write the particle cloud to " + path));
  }

  template <int dim>
  ParticleCloud<dim>
  read_particle_cloud(const std::string &path, std::map<std::string, std::string> &context)
  {
    std::ifstream in(path);
    AssertThrow(in, ExcMessage("cannot read " + path));
    std::vector<std::string> names;
    std::string              line;
    unsigned int             line_number = 0;
    const auto               malformed   = [&]() {
      return ExcMessage(path + ":" + std::to_string(line_number) + ": not a particle cloud line: " + line);
    };
    while (std::getline(in, line) && ++line_number && line.rfind("#", 0) == 0)
      {
        const auto colon = line.find(':');
        if (colon == std::string::npos)
          continue; // a comment
        const std::string key = line.substr(2, colon - 2), value = line.substr(std::min(colon + 2, line.size()));
        if (key == "fields")
          {
            std::istringstream words(value);
            for (std::string w; words >> w;)
              names.push_back(w);
          }
        else
          context[key] = value;
      }
    ParticleCloud<dim> cloud(names);
    std::istringstream header(line);
    std::string        word;
    unsigned int       n = 0;
    AssertThrow((header >> word >> n) && word == "particles", malformed());
    cloud.resize(n);
    for (unsigned int p = 0; p < n; ++p, ++line_number)
      {
        for (unsigned int d = 0; d < dim; ++d)
          in >> cloud.positions[p][d];
        in >> cloud.boundary_tags[p];
        for (unsigned int f = 0; f < cloud.n_fields(); ++f)
          in >> cloud.field(p, f);
      }
    unsigned int n_cells = 0;
    AssertThrow((in >> word >> n_cells) && word == "previous_cells", malformed());
    cloud.previous_cells.resize(std::size_t(n_cells) * (dim + 1));
    for (auto &v : cloud.previous_cells)
      in >> v;
    AssertThrow(in, ExcMessage(path + ": truncated particle cloud"));
    return cloud;
  }

  template void write_particle_cloud(const std::string &, const ParticleCloud<2> &,
                                     const std::map<std::string, std::string> &);
  template void write_particle_cloud(const std::string &, const ParticleCloud<3> &,
                                     const std::map<std::string, std::string> &);
  template ParticleCloud<2> read_particle_cloud(const std::string &, std::map<std::string, std::string> &);
  template ParticleCloud<3> read_particle_cloud(const std::string &, std::map<std::string, std::string> &);
} // namespace pfem_cut
