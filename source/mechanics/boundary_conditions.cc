#include <pfem_cut/base/input_error.h>
#include <pfem_cut/base/string_lists.h>
#include <pfem_cut/mechanics/boundary_conditions.h>

namespace pfem_cut
{
  namespace
  {
    template <int dim>
    std::array<bool, dim>
    parse_mask(const std::string &text, const std::string &parameter)
    {
      std::array<bool, dim> mask{};
      const char *names = "xyz";
      for (const char c : text)
        {
          if (c == ' ')
            continue;
          const char *pos = std::find(names, names + dim, c);
          require_input(pos != names + dim, parameter,
                        std::string("unknown component '") + c + "' (use x, y" + (dim == 3 ? ", z" : "") + ")");
          mask[pos - names] = true;
        }
      return mask;
    }
    /// The entries of an "id: text; ..." parameter, each id at most once: a
    /// second entry for an id would silently replace or merge with the first.
    std::vector<std::pair<unsigned int, std::string>>
    entries_by_id(const std::string &text, const std::string &parameter)
    {
      auto entries = parse_id_list(text, parameter);
      for (std::size_t i = 0; i < entries.size(); ++i)
        for (std::size_t j = 0; j < i; ++j)
          require_input(entries[i].first != entries[j].first, parameter,
                        "boundary " + std::to_string(entries[i].first) + " listed twice");
      return entries;
    }
  } // namespace

  template <int dim>
  void
  MechanicalBoundaryConditions<dim>::declare_parameters(ParameterHandler &prm)
  {
    prm.enter_subsection("Boundary conditions");
    prm.declare_entry("Fixed", "2: xy", Patterns::Anything(),
                      "Zero-displacement components by boundary id: 'id: components; ...', "
                      "e.g. '0: xy; 2: y'.");
    prm.declare_entry("Velocity", "", Patterns::Anything(),
                      "Prescribed velocity [m/s] by boundary id: 'id: components = v_1 ... v_dim; ...', "
                      "e.g. '3: y = 0 -1e-3' imposes v_y = -1e-3 and leaves x free.");
    prm.declare_entry("Traction", "", Patterns::Anything(),
                      "Traction [Pa] by boundary id: 'id: t_1 ... t_dim; ...' (dead load on the "
                      "configuration at the start of each step).");
    prm.declare_entry("Traction ramp time", "0", Patterns::Double(0),
                      "Tractions grow linearly from zero to their full value over this time [s]; "
                      "0 applies them at once.");
    prm.declare_entry("Body force", "", Patterns::Anything(),
                      "Body force per unit volume ρb [N/m³], dim values; empty = none.");
    prm.declare_entry("Reaction boundaries", "", Patterns::List(Patterns::Integer(0, 254)),
                      "Boundary ids whose reaction force goes to statistics.csv and summary.json.");
    prm.leave_subsection();
  }

  template <int dim>
  void
  MechanicalBoundaryConditions<dim>::parse_parameters(ParameterHandler &prm)
  {
    prm.enter_subsection("Boundary conditions");
    const std::string p = "Boundary conditions/";
    for (const auto &[id, text] : entries_by_id(prm.get("Fixed"), p + "Fixed"))
      fixed[id] = parse_mask<dim>(text, p + "Fixed");
    for (const auto &[id, text] : entries_by_id(prm.get("Velocity"), p + "Velocity"))
      {
        const auto eq = text.find('=');
        require_input(eq != std::string::npos, p + "Velocity", "entry '" + text + "' needs 'components = values'");
        const auto mask   = parse_mask<dim>(text.substr(0, eq), p + "Velocity");
        const auto values = parse_doubles(text.substr(eq + 1), p + "Velocity");
        require_input(values.size() == dim, p + "Velocity", "needs " + std::to_string(dim) + " values");
        Tensor<1, dim> v;
        for (unsigned int d = 0; d < dim; ++d)
          v[d] = values[d];
        velocity[id] = {mask, v};
        require_input(fixed.count(id) == 0, p + "Velocity", "id " + std::to_string(id) + " is also Fixed");
      }
    for (const auto &[id, text] : entries_by_id(prm.get("Traction"), p + "Traction"))
      {
        const auto values = parse_doubles(text, p + "Traction");
        require_input(values.size() == dim, p + "Traction", "needs " + std::to_string(dim) + " values");
        for (unsigned int d = 0; d < dim; ++d)
          traction[id][d] = values[d];
      }
    traction_ramp_time = prm.get_double("Traction ramp time");
    const auto b = parse_doubles(prm.get("Body force"), p + "Body force");
    require_input(b.empty() || b.size() == dim, p + "Body force", "needs " + std::to_string(dim) + " values or none");
    for (unsigned int d = 0; d < b.size(); ++d)
      body_force[d] = b[d];
    for (const int id : Utilities::string_to_int(Utilities::split_string_list(prm.get("Reaction boundaries"))))
      {
        require_input(std::find(reaction_ids.begin(), reaction_ids.end(), id) == reaction_ids.end(),
                      p + "Reaction boundaries", "boundary " + std::to_string(id) + " listed twice");
        reaction_ids.push_back(id);
      }
    prm.leave_subsection();
  }

  template struct MechanicalBoundaryConditions<2>;
  template struct MechanicalBoundaryConditions<3>;
} // namespace pfem_cut
