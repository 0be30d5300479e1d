#include <pfem_cut/constitutive/j2_plasticity.h>
#include <pfem_cut/thermal/melting_temperature.h>

#include <limits>

namespace pfem_cut
{
  double
  melting_temperature(const ConstitutiveModel &model)
  {
    // Asked of the concrete law: the constitutive interface has no notion of
    // a melting point, and only Johnson–Cook among the registered laws has one.
    if (const auto *j2 = dynamic_cast<const J2Plasticity *>(&model))
      if (const auto *jc = dynamic_cast<const JohnsonCookHardening *>(&j2->hardening_law()))
        return jc->constants().Tmelt;
    return std::numeric_limits<double>::infinity();
  }
} // namespace pfem_cut
