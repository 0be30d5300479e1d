#pragma once

#include <deal.II/base/parameter_handler.h>

#include <pfem_cut/base/input_error.h>

#include <functional>
#include <map>
#include <memory>
#include <string>

namespace pfem_cut
{
  /**
   * The registry of one kind of plugin (constitutive models, hardening laws),
   * in the style of ASPECT's plugins: each plugin registers its name, the
   * parameter subsection it reads, a description, a static
   * declare_parameters and a factory that parses that subsection. The
   * selection parameter lists the registered names, so a plugin compiled
   * into the library or into a test file appears in `--print-parameters`
   * with no edit elsewhere.
   *
   * Each Interface instantiates it once, in the interface's own .cc file
   * (`extern template` in its header), so that every shared object that
   * registers a plugin sees the same registry.
   */
  template <class Interface>
  class PluginRegistry
  {
  public:
    using Declare = std::function<void(dealii::ParameterHandler &)>;
    using Create  = std::function<std::unique_ptr<Interface>(dealii::ParameterHandler &)>;

    struct Entry
    {
      std::string subsection;
      std::string description;
      Declare     declare;
      Create      create;
    };

    /// Registers a plugin; returns true, for the static initialiser of a
    /// registration macro.
    static bool add(const std::string &name,
                    const std::string &subsection,
                    const std::string &description,
                    Declare            declare,
                    Create             create)
    {
      registry()[name] = Entry{subsection, description, std::move(declare), std::move(create)};
      return true;
    }

    /// The registered names as a Patterns::Selection string ("a|b|c").
    static std::string names_pattern()
    {
      std::string names;
      for (const auto &[name, entry] : registry())
        names += (names.empty() ? "" : "|") + name;
      return names;
    }

    /// Declares `selection` (with `default_name` and a documentation that
    /// starts with `introduction` and lists every plugin) and every plugin's
    /// subsection, inside the current subsection.
    static void declare_parameters(dealii::ParameterHandler &prm,
                                   const std::string        &selection,
                                   const std::string        &default_name,
                                   const std::string        &introduction)
    {
      std::string doc = introduction;
      for (const auto &[name, entry] : registry())
        doc += " '" + name + "'" + (entry.subsection == name ? "" : " (subsection " + entry.subsection + ")") +
               ": " + entry.description + ".";
      prm.declare_entry(selection, default_name, dealii::Patterns::Selection(names_pattern()), doc);
      for (const auto &[name, entry] : registry())
        {
          prm.enter_subsection(entry.subsection);
          entry.declare(prm);
          prm.leave_subsection();
        }
    }

    /// Creates the plugin named by `selection` and lets it parse its
    /// subsection. An unknown name is an InputError naming `selection_path`.
    static std::unique_ptr<Interface> create(dealii::ParameterHandler &prm,
                                             const std::string        &selection,
                                             const std::string        &selection_path)
    {
      const std::string name = prm.get(selection);
      const auto        it   = registry().find(name);
      require_input(it != registry().end(), selection_path, "unknown name '" + name + "'; known: " + names_pattern());
      prm.enter_subsection(it->second.subsection);
      try
        {
          auto plugin = it->second.create(prm);
          prm.leave_subsection();
          return plugin;
        }
      catch (...)
        {
          prm.leave_subsection();
          throw;
        }
    }

  private:
    static std::map<std::string, Entry> &registry()
    {
      static std::map<std::string, Entry> plugins;
      return plugins;
    }
  };
} // namespace pfem_cut
