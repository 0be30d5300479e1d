#include <pfem_cut/base/input_error.h>
#include <pfem_cut/constitutive/hardening_law.h>

namespace pfem_cut
{
  template class PluginRegistry<HardeningLaw>;

  bool
  HardeningLawFactory::register_law(const std::string &name,
                                    const std::string &subsection,
                                    const std::string &description,
                                    Registry::Declare  declare,
                                    Registry::Create   create)
  {
    return Registry::add(name, subsection, description, std::move(declare),
                         [subsection, create = std::move(create)](ParameterHandler &prm) {
                           try
                             {
                               return create(prm);
                             }
                           catch (const InputError &e)
                             {
                               throw e.within(subsection);
                             }
                         });
  }

  void
  HardeningLawFactory::declare_parameters(ParameterHandler &prm)
  {
    Registry::declare_parameters(prm, "Hardening law", "johnson cook",
                                 "Isotropic hardening law σ_y(ξ, ξ̇, θ). Registered laws:");
  }

  std::unique_ptr<HardeningLaw>
  HardeningLawFactory::create(ParameterHandler &prm)
  {
    return Registry::create(prm, "Hardening law", "Hardening law");
  }
} // namespace pfem_cut
