// Bad thermal input fails with an InputError that names the parameter:
// non-positive conductivity or heat capacity, a Taylor–Quinney coefficient
// outside [0, 1], malformed boundary conditions, and Tmelt <= T0 of the
// Johnson–Cook law (checked where the law is parsed, hardening_law.cc).
// Valid limits (χ = 0, χ = 1) and the defaults must be accepted.
#include <deal.II/base/mpi.h>
#include <deal.II/base/parameter_handler.h>

#include <pfem_cut/constitutive/constitutive_model.h>
#include <pfem_cut/base/input_error.h>
#include <pfem_cut/thermal/thermal_parameters.h>

#include <cstdio>
#include <string>

using namespace pfem_cut;

namespace
{
  int failures = 0;

  /// Parses `body` inside "subsection Thermal"; returns the parameter named
  /// by the InputError, "" if none was thrown.
  std::string
  thermal_error(const std::string &body, ThermalParameters *out = nullptr)
  {
    ParameterHandler prm;
    ThermalParameters::declare_parameters(prm);
    prm.parse_input_from_string("subsection Thermal\n" + body + "\nend\n");
    ThermalParameters p;
    try
      {
        p.parse_parameters(prm);
      }
    catch (const InputError &e)
      {
        std::printf("    message: %s\n", e.what());
        return e.parameter;
      }
    if (out)
      *out = p;
    return "";
  }

  void
  expect(const std::string &body, const std::string &parameter)
  {
    const std::string got = thermal_error(body);
    const bool        ok  = got == parameter;
    std::printf("%-52s -> error on '%s' (expected '%s')  %s\n", body.c_str(), got.c_str(), parameter.c_str(),
                ok ? "ok" : "FAIL");
    if (!ok)
      ++failures;
  }
} // namespace

int
main(int argc, char **argv)
{
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);

  expect("set Conductivity = 0", "Thermal/Conductivity");
  expect("set Conductivity = -14", "Thermal/Conductivity");
  expect("set Heat capacity = 0", "Thermal/Heat capacity");
  expect("set Heat capacity = -3.5e6", "Thermal/Heat capacity");
  expect("set Taylor-Quinney coefficient = -0.1", "Thermal/Taylor-Quinney coefficient");
  expect("set Taylor-Quinney coefficient = 1.01", "Thermal/Taylor-Quinney coefficient");
  expect("set Initial temperature = 0", "Thermal/Initial temperature");
  expect("set Prescribed temperature = 0 400", "Thermal/Prescribed temperature");
  expect("set Prescribed temperature = 0: 400, 500", "Thermal/Prescribed temperature");
  expect("set Prescribed flux = x: 1e5", "Thermal/Prescribed flux");
  expect("set Convection = 1: 10", "Thermal/Convection");
  expect("set Convection = 1: -10, 293", "Thermal/Convection");
  expect("set Prescribed temperature = 1: 400\nset Convection = 1: 10, 293", "Thermal/Prescribed temperature");
  // Accepted: the defaults and the limits of χ.
  expect("", "");
  expect("set Taylor-Quinney coefficient = 0", "");
  expect("set Taylor-Quinney coefficient = 1", "");
  {
    ThermalParameters p;
    const std::string got =
      thermal_error("set Enabled = true\nset Prescribed temperature = 0: 400; 2: 300\nset Prescribed flux = 1: 1e5\n"
                    "set Convection = 3: 25, 293.15",
                    &p);
    const bool ok = got.empty() && p.enabled && p.prescribed_temperature.at(0) == 400 &&
                    p.prescribed_temperature.at(2) == 300 && p.prescribed_flux.at(1) == 1e5 &&
                    p.convection.at(3).h == 25 && p.convection.at(3).T_inf == 293.15;
    std::printf("%-52s -> %s\n", "full boundary-condition set parsed", ok ? "ok" : "FAIL");
    failures += !ok;
  }
  {
    // Defaults are Table 4 and adiabatic, thermal off.
    ThermalParameters p;
    thermal_error("", &p);
    const bool ok = !p.enabled && p.heat_capacity == 3.5155e6 && p.conductivity == 14 && p.taylor_quinney == 0.9 &&
                    p.initial_temperature == 293.15 && p.prescribed_temperature.empty() &&
                    p.prescribed_flux.empty() && p.convection.empty();
    std::printf("%-52s -> %s\n", "defaults: off, Table 4, adiabatic", ok ? "ok" : "FAIL");
    failures += !ok;
  }

  // Tmelt <= T0 in the Johnson–Cook law, through the model factory.
  for (const std::string tmelt : {"293.15", "200"})
    {
      ParameterHandler prm;
      ConstitutiveModelFactory::declare_parameters(prm);
      prm.parse_input_from_string("subsection Constitutive model\n set Model name = J2 plasticity\n"
                                  " subsection J2 plasticity\n  set Hardening law = johnson cook\n"
                                  "  subsection Johnson-Cook\n   set Tmelt = " +
                                  tmelt + "\n  end\n end\nend\n");
      std::string got;
      try
        {
          ConstitutiveModelFactory::create(prm);
        }
      catch (const InputError &e)
        {
          std::printf("    message: %s\n", e.what());
          got = e.parameter;
        }
      const bool ok = got.find("Tmelt") != std::string::npos;
      std::printf("%-52s -> error on '%s'  %s\n", ("Tmelt = " + tmelt + " (T0 = 293.15)").c_str(), got.c_str(),
                  ok ? "ok" : "FAIL");
      failures += !ok;
    }

  std::printf("%s: %d failure(s)\n", failures ? "FAILED" : "PASSED", failures);
  return failures ? 1 : 0;
}
