#include <pfem_cut/constitutive/constitutive_model.h>

#include <deal.II/base/exceptions.h>

namespace pfem_cut
{
  void
  ConstitutiveModel::pack_state(const MaterialState &s, double *v) const
  {
    // StateLayout::standard() order; b̄ᵉ in the order xx yy zz xy xz yz.
    v[0]  = s.be_bar[0][0];
    v[1]  = s.be_bar[1][1];
    v[2]  = s.be_bar[2][2];
    v[3]  = s.be_bar[0][1];
    v[4]  = s.be_bar[0][2];
    v[5]  = s.be_bar[1][2];
    v[6]  = s.J;
    v[7]  = s.xi;
    v[8]  = s.xi_rate;
    v[9]  = s.yield_stress;
    v[10] = s.plastic_power();
  }

  void
  ConstitutiveModel::unpack_state(const double *v, MaterialState &s) const
  {
    s.be_bar[0][0] = v[0];
    s.be_bar[1][1] = v[1];
    s.be_bar[2][2] = v[2];
    s.be_bar[0][1] = v[3];
    s.be_bar[0][2] = v[4];
    s.be_bar[1][2] = v[5];
    s.J            = v[6];
    s.xi           = v[7];
    s.xi_rate      = v[8];
    s.yield_stress = v[9];
  }

  template class PluginRegistry<ConstitutiveModel>;

  bool
  ConstitutiveModelFactory::register_model(const std::string                                  &name,
                                           const std::string                                  &description,
                                           Registry::Declare                                   declare,
                                           std::function<std::unique_ptr<ConstitutiveModel>()> create)
  {
    return Registry::add(name, name, description, std::move(declare),
                         [create = std::move(create)](ParameterHandler &prm) {
                           auto model = create();
                           model->parse_parameters(prm);
                           return model;
                         });
  }

  void
  ConstitutiveModelFactory::declare_parameters(ParameterHandler &prm)
  {
    prm.enter_subsection("Constitutive model");
    Registry::declare_parameters(prm, "Model name", "J2 plasticity",
                                 "The constitutive model of the workpiece. Registered models:");
    prm.leave_subsection();
  }

  std::unique_ptr<ConstitutiveModel>
  ConstitutiveModelFactory::create(ParameterHandler &prm)
  {
    prm.enter_subsection("Constitutive model");
    try
      {
        auto model = Registry::create(prm, "Model name", "Constitutive model/Model name");
        prm.leave_subsection();
        return model;
      }
    catch (...)
      {
        prm.leave_subsection();
        throw;
      }
  }
} // namespace pfem_cut
