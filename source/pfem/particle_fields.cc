#include <pfem_cut/pfem/particle_fields.h>
#include <pfem_cut/pfem/transfer.h>

#include <algorithm>

namespace pfem_cut
{
  namespace
  {
    template <int dim>
    std::vector<std::string>
    vector_field_names(const std::string &prefix)
    {
      std::vector<std::string> names;
      for (unsigned int d = 0; d < dim; ++d)
        names.push_back(prefix + "xyz"[d]);
      return names;
    }
  } // namespace

  template <int dim>
  std::vector<std::string>
  carried_field_names(const std::vector<ParticleFieldCarrier<dim> *> &carriers)
  {
    std::vector<std::string> names;
    for (const auto *carrier : carriers)
      for (const auto &name : carrier->field_names())
        names.push_back(name);
    return names;
  }

  template <int dim>
  MechanicsParticleFields<dim>::MechanicsParticleFields(MixedMechanics<dim>         &mechanics,
                                                        std::vector<Tensor<1, dim>> &displacement)
    : mechanics(mechanics)
    , displacement(displacement)
  {}

  template <int dim>
  std::vector<std::string>
  MechanicsParticleFields<dim>::field_names() const
  {
    std::vector<std::string> names = vector_field_names<dim>("u");
    for (const auto &name : vector_field_names<dim>("du"))
      names.push_back(name);
    names.push_back("p");
    return names;
  }

  template <int dim>
  void
  MechanicsParticleFields<dim>::pack(ParticleCloud<dim> &cloud) const
  {
    const std::vector<std::string> u = vector_field_names<dim>("u"), du = vector_field_names<dim>("du");
    const auto                    &increment = mechanics.vertex_increment();
    for (unsigned int d = 0; d < dim; ++d)
      {
        const unsigned int fu = cloud.field_index(u[d]), fdu = cloud.field_index(du[d]);
        for (unsigned int v = 0; v < cloud.size(); ++v)
          {
            cloud.field(v, fu)  = displacement[v][d];
            cloud.field(v, fdu) = increment[v][d];
          }
      }
    cloud.set_field(cloud.field_index("p"), mechanics.vertex_pressure());
  }

  template <int dim>
  void
  MechanicsParticleFields<dim>::unpack(const ParticleCloud<dim> &cloud)
  {
    const unsigned int              n  = cloud.size();
    const std::vector<std::string>  u  = vector_field_names<dim>("u"), du = vector_field_names<dim>("du");
    std::vector<Tensor<1, dim>>     increment(n);
    displacement.assign(n, Tensor<1, dim>());
    for (unsigned int d = 0; d < dim; ++d)
      {
        const unsigned int fu = cloud.field_index(u[d]), fdu = cloud.field_index(du[d]);
        for (unsigned int v = 0; v < n; ++v)
          {
            displacement[v][d] = cloud.field(v, fu);
            increment[v][d]    = cloud.field(v, fdu);
          }
      }
    mechanics.set_vertex_fields(increment, cloud.get_field(cloud.field_index("p")));
  }

  template <int dim>
  ThermalParticleFields<dim>::ThermalParticleFields(StaggeredThermal<dim> &thermal)
    : thermal(thermal)
  {}

  template <int dim>
  std::vector<std::string>
  ThermalParticleFields<dim>::field_names() const
  {
    if (!thermal.enabled())
      return {};
    return {"T"};
  }

  template <int dim>
  void
  ThermalParticleFields<dim>::pack(ParticleCloud<dim> &cloud) const
  {
    if (thermal.enabled())
      cloud.set_field(cloud.field_index("T"), thermal.vertex_temperature());
  }

  template <int dim>
  void
  ThermalParticleFields<dim>::unpack(const ParticleCloud<dim> &cloud)
  {
    if (thermal.enabled())
      thermal.remeshed(cloud.get_field(cloud.field_index("T")));
  }

  template <int dim>
  ParticleStateHistory<dim>::ParticleStateHistory(const ConstitutiveModel &model)
    : model(model)
  {}

  template <int dim>
  std::vector<std::string>
  ParticleStateHistory<dim>::field_names() const
  {
    return transfer::history_field_names(model.state_layout());
  }

  template <int dim>
  void
  ParticleStateHistory<dim>::pack(ParticleCloud<dim> &cloud) const
  {
    const unsigned int nf    = model.state_layout().n_values();
    const unsigned int first = cloud.field_index(field_names()[0]);
    std::vector<double> virgin(nf);
    model.pack_state(MaterialState(), virgin.data());
    for (unsigned int v = 0; v < cloud.size(); ++v)
      {
        const double *from = values.empty() ? virgin.data() : values.data() + std::size_t(v) * nf;
        std::copy(from, from + nf, cloud.fields_of(v) + first);
      }
  }

  template <int dim>
  void
  ParticleStateHistory<dim>::unpack(const ParticleCloud<dim> &cloud)
  {
    const unsigned int nf    = model.state_layout().n_values();
    const unsigned int first = cloud.field_index(field_names()[0]);
    values.resize(std::size_t(cloud.size()) * nf);
    for (unsigned int v = 0; v < cloud.size(); ++v)
      std::copy(cloud.fields_of(v) + first, cloud.fields_of(v) + first + nf, values.data() + std::size_t(v) * nf);
  }

  template std::vector<std::string> carried_field_names(const std::vector<ParticleFieldCarrier<2> *> &);
  template std::vector<std::string> carried_field_names(const std::vector<ParticleFieldCarrier<3> *> &);
  template class MechanicsParticleFields<2>;
  template class MechanicsParticleFields<3>;
  template class ThermalParticleFields<2>;
  template class ThermalParticleFields<3>;
  template class ParticleStateHistory<2>;
  template class ParticleStateHistory<3>;
} // namespace pfem_cut
