#pragma once

#include <stdexcept>
#include <string>

namespace pfem_cut
{
  /**
   * A user-input error: names the parameter (as "Section/Name") and why it is
   * wrong. main() catches it, prefixes the file name, prints one line and
   * exits with code 2 before any output is written.
   */
  class InputError : public std::runtime_error
  {
  public:
    InputError(const std::string &parameter, const std::string &why)
      : std::runtime_error(parameter + ": " + why), parameter(parameter), why(why)
    {}
    /// Prefixes the enclosing section, e.g. "Constitutive model/J2 plasticity".
    InputError within(const std::string &section) const
    {
      return InputError(section + "/" + parameter, why);
    }
    std::string parameter, why;
  };

  inline void
  require_input(bool condition, const std::string &parameter, const std::string &why)
  {
    if (!condition)
      throw InputError(parameter, why);
  }
} // namespace pfem_cut
