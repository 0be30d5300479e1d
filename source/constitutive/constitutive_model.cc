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

  std::map<std::string, ConstitutiveModelFactory::Entry> &
  ConstitutiveModelFactory::registry()
  {
    static std::map<std::string, Entry> models;
    return models;
  }

  bool
  ConstitutiveModelFactory::register_model(const std::string &name,
                                           const std::string &description,
                                           Declare            declare,
                                           Create             create)
  {
    registry()[name] = Entry{description, std::move(declare), std::move(create)};
    return true;
  }

  std::string
  ConstitutiveModelFactory::names_pattern()
  {
    std::string names;
    for (const auto &[name, entry] : registry())
      names += (names.empty() ? "" : "|") + name;
    return names;
  }

  void
  ConstitutiveModelFactory::declare_parameters(ParameterHandler &prm)
  {
    prm.enter_subsection("Constitutive model");
    std::string doc = "The constitutive model of the workpiece. Registered models:";
    for (const auto &[name, entry] : registry())
      doc += " '" + name + "': " + entry.description + ".";
    prm.declare_entry("Model name", "J2 plasticity", Patterns::Selection(names_pattern()), doc);
    for (const auto &[name, entry] : registry())
      {
        prm.enter_subsection(name);
        entry.declare(prm);
        prm.leave_subsection();
      }
    prm.leave_subsection();
  }

  std::unique_ptr<ConstitutiveModel>
  ConstitutiveModelFactory::create(ParameterHandler &prm)
  {
    prm.enter_subsection("Constitutive model");
    const std::string name = prm.get("Model name");
    const auto        it   = registry().find(name);
    AssertThrow(it != registry().end(),
                ExcMessage("Constitutive model/Model name: unknown model '" + name +
                           "'; known: " + names_pattern()));
    auto model = it->second.create();
    prm.enter_subsection(name);
    model->parse_parameters(prm);
    prm.leave_subsection();
    prm.leave_subsection();
    return model;
  }
} // namespace pfem_cut
