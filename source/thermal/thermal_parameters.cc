#include <pfem_cut/base/input_error.h>
#include <pfem_cut/base/string_lists.h>
#include <pfem_cut/thermal/thermal_parameters.h>

#include <cmath>
#include <map>
#include <string>
#include <vector>

namespace pfem_cut
{
  namespace
  {
    /// The "id: values" entries of `parameter`, each with n values (`what`
    /// names them in the error message) and each id at most once.
    std::map<unsigned int, std::vector<double>>
    values_per_boundary(const std::string &text, const std::string &parameter, std::size_t n,
                        const std::string &what)
    {
      std::map<unsigned int, std::vector<double>> values;
      for (const auto &[id, entry] : parse_id_list(text, parameter))
        {
          auto v = parse_doubles(entry, parameter);
          require_input(v.size() == n, parameter,
                        "boundary " + std::to_string(id) + " needs " + what + ", got '" + entry + "'");
          require_input(values.count(id) == 0, parameter, "boundary " + std::to_string(id) + " listed twice");
          values[id] = std::move(v);
        }
      return values;
    }
  } // namespace

  void
  ThermalParameters::declare_parameters(ParameterHandler &prm)
  {
    prm.enter_subsection("Thermal");
    prm.declare_entry("Enabled", "false", Patterns::Bool(),
                      "Solve the heat equation (Eq. 1, third line) staggered with the mechanics "
                      "(Section 2.3). Off: no temperature DoFs, assembly or output; the mechanics "
                      "sees the uniform Physics/Temperature.");
    prm.declare_entry("Heat capacity", "3.5155e6", Patterns::Double(),
                      "ρc [J/(m³K)], heat capacity per unit volume (Table 4).");
    prm.declare_entry("Conductivity", "14", Patterns::Double(),
                      "k [W/(mK)], thermal conductivity (Table 4).");
    prm.declare_entry("Taylor-Quinney coefficient", "0.9", Patterns::Double(),
                      "χ in [0, 1]: fraction of the plastic power σ_y ξ̇ turned into heat (Eq. 5).");
    prm.declare_entry("Initial temperature", "293.15", Patterns::Double(),
                      "θ at t = 0 [K] (T0 of Table 4).");
    prm.declare_entry("Prescribed temperature", "", Patterns::Anything(),
                      "Γ_Dθ (Eq. 2): 'id: θ̄; id: θ̄' with θ̄ in K.");
    prm.declare_entry("Prescribed flux", "", Patterns::Anything(),
                      "Γ_Nθ (Eq. 2): 'id: q̄; ...' with q̄ = −k∇θ·n in W/m² (positive = heat leaves).");
    prm.declare_entry("Convection", "", Patterns::Anything(),
                      "Convection to the ambient: 'id: h, T_inf; ...', q̄ = h (θ − T_inf), h in "
                      "W/(m²K), T_inf in K. Boundaries listed nowhere are adiabatic (the paper's "
                      "default: no exchange with the tool).");
    prm.declare_entry("Lumped capacity", "false", Patterns::Bool(),
                      "Row-sum lumping of the capacity matrix ∫ρc N Nᵀ (Eq. 4, F_θ,dyn). Off: "
                      "consistent, as printed in the paper.");
    prm.declare_entry("Heat source temperature", "start of step", Patterns::Selection("start of step|end of step"),
                      "Temperature at which σ_y enters the plastic heat D = χ σ_y ξ̇ (Eq. 5), with ξ and ξ̇ "
                      "of the mechanical step: 'end of step' = θ_{n+1}, inside the heat equation's Newton "
                      "(backward Euler; with thermal softening D vanishes at T_melt); 'start of step' = θ_n, "
                      "the temperature the mechanics used (explicit, energy-consistent with the mechanical "
                      "dissipation; the default: on the benchmark grid of doc/performance.md 'end of step' "
                      "made three more runs fail). With either, no node passes Johnson-Cook's Tmelt: the "
                      "plastic heat that would heat a node past it is clipped and reported "
                      "(summary.json plastic_heat_clipped_at_melting; doc/thermal.md).");
    prm.declare_entry("Max Newton iterations", "10", Patterns::Integer(1),
                      "Newton iterations of one heat solve before the step counts as failed.");
    prm.declare_entry("Residual tolerance", "1e-10", Patterns::Double(0),
                      "Relative residual |R| / (sum of the magnitudes of its terms).");
    prm.leave_subsection();
  }

  void
  ThermalParameters::parse_parameters(ParameterHandler &prm)
  {
    prm.enter_subsection("Thermal");
    enabled             = prm.get_bool("Enabled");
    heat_capacity       = prm.get_double("Heat capacity");
    conductivity        = prm.get_double("Conductivity");
    taylor_quinney      = prm.get_double("Taylor-Quinney coefficient");
    initial_temperature = prm.get_double("Initial temperature");
    lumped_capacity     = prm.get_bool("Lumped capacity");
    source_at_end_of_step = prm.get("Heat source temperature") == "end of step";
    max_iterations      = prm.get_integer("Max Newton iterations");
    residual_tolerance  = prm.get_double("Residual tolerance");
    const std::string t_text = prm.get("Prescribed temperature");
    const std::string q_text = prm.get("Prescribed flux");
    const std::string h_text = prm.get("Convection");
    prm.leave_subsection();

    prescribed_temperature.clear();
    prescribed_flux.clear();
    convection.clear();
    for (const auto &[id, v] : values_per_boundary(t_text, "Thermal/Prescribed temperature", 1, "one value"))
      prescribed_temperature[id] = v[0];
    for (const auto &[id, v] : values_per_boundary(q_text, "Thermal/Prescribed flux", 1, "one value"))
      prescribed_flux[id] = v[0];
    for (const auto &[id, v] : values_per_boundary(h_text, "Thermal/Convection", 2, "'h, T_inf'"))
      convection[id] = Convection{v[0], v[1]};
    check();
  }

  void
  ThermalParameters::check() const
  {
    // A non-positive ρc or k makes the backward-Euler operator indefinite:
    // the heat equation would be ill-posed, not just inaccurate.
    require_input(std::isfinite(heat_capacity) && heat_capacity > 0, "Thermal/Heat capacity",
                  "must be > 0, got " + std::to_string(heat_capacity));
    require_input(std::isfinite(conductivity) && conductivity > 0, "Thermal/Conductivity",
                  "must be > 0, got " + std::to_string(conductivity));
    // χ is a fraction of the plastic power (Eq. 5).
    require_input(taylor_quinney >= 0 && taylor_quinney <= 1, "Thermal/Taylor-Quinney coefficient",
                  "must lie in [0, 1], got " + std::to_string(taylor_quinney));
    require_input(initial_temperature > 0, "Thermal/Initial temperature",
                  "must be > 0 K, got " + std::to_string(initial_temperature));
    for (const auto &[id, value] : prescribed_temperature)
      {
        require_input(value > 0, "Thermal/Prescribed temperature",
                      "boundary " + std::to_string(id) + ": must be > 0 K, got " + std::to_string(value));
        // A boundary is either Γ_Dθ or Γ_Nθ (Eq. 2), never both.
        require_input(prescribed_flux.count(id) == 0 && convection.count(id) == 0,
                      "Thermal/Prescribed temperature",
                      "boundary " + std::to_string(id) + " also has a flux or convection condition");
      }
    for (const auto &[id, c] : convection)
      {
        require_input(c.h >= 0, "Thermal/Convection",
                      "boundary " + std::to_string(id) + ": h must be >= 0, got " + std::to_string(c.h));
        require_input(c.T_inf > 0, "Thermal/Convection",
                      "boundary " + std::to_string(id) + ": T_inf must be > 0 K, got " +
                        std::to_string(c.T_inf));
      }
    require_input(residual_tolerance > 0, "Thermal/Residual tolerance", "must be > 0");
    require_input(max_iterations >= 1, "Thermal/Max Newton iterations", "must be >= 1");
  }
} // namespace pfem_cut
