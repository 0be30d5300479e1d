#include <pfem_cut/constitutive/hardening_law.h>
#include <pfem_cut/base/input_error.h>

namespace pfem_cut
{
  std::map<std::string, HardeningLawFactory::Entry> &
  HardeningLawFactory::registry()
  {
    static std::map<std::string, Entry> laws;
    return laws;
  }

  bool
  HardeningLawFactory::register_law(const std::string &name,
                                    const std::string &subsection,
                                    const std::string &description,
                                    Declare            declare,
                                    Create             create)
  {
    registry()[name] = Entry{subsection, description, std::move(declare), std::move(create)};
    return true;
  }

  std::string
  HardeningLawFactory::names_pattern()
  {
    std::string names;
    for (const auto &[name, entry] : registry())
      names += (names.empty() ? "" : "|") + name;
    return names;
  }

  void
  HardeningLawFactory::declare_parameters(ParameterHandler &prm)
  {
    std::string doc = "Isotropic hardening law σ_y(ξ, ξ̇, θ). Registered laws:";
    for (const auto &[name, entry] : registry())
      doc += " '" + name + "' (subsection " + entry.subsection + "): " + entry.description + ".";
    prm.declare_entry("Hardening law", "johnson cook", Patterns::Selection(names_pattern()), doc);
    for (const auto &[name, entry] : registry())
      {
        prm.enter_subsection(entry.subsection);
        entry.declare(prm);
        prm.leave_subsection();
      }
  }

  std::unique_ptr<HardeningLaw>
  HardeningLawFactory::create(ParameterHandler &prm)
  {
    const std::string name = prm.get("Hardening law");
    const auto        it   = registry().find(name);
    require_input(it != registry().end(), "Hardening law",
                  "unknown law '" + name + "'; known: " + names_pattern());
    prm.enter_subsection(it->second.subsection);
    try
      {
        auto law = it->second.create(prm);
        prm.leave_subsection();
        return law;
      }
    catch (const InputError &e)
      {
        prm.leave_subsection();
        throw e.within(it->second.subsection);
      }
  }
} // namespace pfem_cut
