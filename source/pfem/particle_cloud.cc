#include <pfem_cut/pfem/particle_cloud.h>

#include <deal.II/base/exceptions.h>

#include <algorithm>

namespace pfem_cut
{
  template <int dim>
  ParticleCloud<dim>::ParticleCloud(const std::vector<std::string> &field_names)
    : names(field_names)
  {}

  template <int dim>
  unsigned int
  ParticleCloud<dim>::find_field(const std::string &name) const
  {
    const auto it = std::find(names.begin(), names.end(), name);
    return it == names.end() ? numbers::invalid_unsigned_int : unsigned(it - names.begin());
  }

  template <int dim>
  unsigned int
  ParticleCloud<dim>::field_index(const std::string &name) const
  {
    const unsigned int f = find_field(name);
    AssertThrow(f != numbers::invalid_unsigned_int,
                ExcMessage("ParticleCloud: no nodal field named '" + name + "'"));
    return f;
  }

  template <int dim>
  unsigned int
  ParticleCloud<dim>::add_field(const std::string &name)
  {
    const unsigned int existing = find_field(name);
    if (existing != numbers::invalid_unsigned_int)
      return existing;
    const unsigned int old_n = names.size(), n = size();
    std::vector<double> v(std::size_t(n) * (old_n + 1), 0.0);
    for (unsigned int p = 0; p < n; ++p)
      std::copy(values.begin() + std::size_t(p) * old_n, values.begin() + std::size_t(p + 1) * old_n,
                v.begin() + std::size_t(p) * (old_n + 1));
    values.swap(v);
    names.push_back(name);
    return old_n;
  }

  template <int dim>
  void
  ParticleCloud<dim>::resize(unsigned int n)
  {
    positions.resize(n);
    boundary_tags.resize(n, 0);
    values.resize(std::size_t(n) * names.size(), 0.0);
  }

  template <int dim>
  unsigned int
  ParticleCloud<dim>::add_particle(const Point<dim> &x, std::uint64_t tags, const double *v)
  {
    positions.push_back(x);
    boundary_tags.push_back(tags);
    if (v)
      values.insert(values.end(), v, v + names.size());
    else
      values.resize(values.size() + names.size(), 0.0);
    return positions.size() - 1;
  }

  template <int dim>
  std::vector<double>
  ParticleCloud<dim>::get_field(unsigned int f) const
  {
    std::vector<double> v(size());
    for (unsigned int p = 0; p < size(); ++p)
      v[p] = field(p, f);
    return v;
  }

  template <int dim>
  void
  ParticleCloud<dim>::set_field(unsigned int f, const std::vector<double> &v)
  {
    AssertThrow(v.size() == size(), ExcMessage("ParticleCloud::set_field: size mismatch"));
    for (unsigned int p = 0; p < size(); ++p)
      field(p, f) = v[p];
  }

  template <int dim>
  std::vector<std::uint64_t>
  boundary_tags_of(const SimplexMesh<dim> &mesh)
  {
    std::vector<std::uint64_t> tags(mesh.vertices.size(), 0);
    for (const auto &face : mesh.boundary_faces)
      if (face.id < 64)
        for (const unsigned int v : face.vertices)
          tags[v] |= std::uint64_t(1) << face.id;
    return tags;
  }

  template <int dim>
  ParticleCloud<dim>
  make_particle_cloud(const SimplexMesh<dim> &mesh, const std::vector<std::string> &field_names)
  {
    ParticleCloud<dim> cloud(field_names);
    cloud.positions     = mesh.vertices;
    cloud.boundary_tags = boundary_tags_of(mesh);
    cloud.values.assign(std::size_t(mesh.vertices.size()) * field_names.size(), 0.0);
    return cloud;
  }

  template <int dim>
  void
  update_positions(ParticleCloud<dim> &cloud, const Triangulation<dim> &tria)
  {
    AssertThrow(tria.n_vertices() == cloud.size(),
                ExcMessage("update_positions: the triangulation has " + std::to_string(tria.n_vertices()) +
                           " vertices, the cloud " + std::to_string(cloud.size()) + " particles"));
    cloud.positions = tria.get_vertices();
  }

  template class ParticleCloud<2>;
  template class ParticleCloud<3>;
  template std::vector<std::uint64_t> boundary_tags_of(const SimplexMesh<2> &);
  template std::vector<std::uint64_t> boundary_tags_of(const SimplexMesh<3> &);
  template ParticleCloud<2> make_particle_cloud(const SimplexMesh<2> &, const std::vector<std::string> &);
  template ParticleCloud<3> make_particle_cloud(const SimplexMesh<3> &, const std::vector<std::string> &);
  template void update_positions(ParticleCloud<2> &, const Triangulation<2> &);
  template void update_positions(ParticleCloud<3> &, const Triangulation<3> &);
} // namespace pfem_cut
