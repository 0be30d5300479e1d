#pragma once

#include <deal.II/base/parameter_handler.h>
#include <deal.II/grid/tria.h>

#include <pfem_cut/constitutive/constitutive_model.h>
#include <pfem_cut/core/run_parameters.h>
#include <pfem_cut/geometry/initial_geometry.h>
#include <pfem_cut/mechanics/boundary_conditions.h>
#include <pfem_cut/mechanics/mixed_mechanics.h>

#include <fstream>
#include <memory>
#include <string>
#include <vector>

namespace pfem_cut
{
  /// Declares every parameter of the program (the --print-parameters set).
  void declare_all_parameters(ParameterHandler &prm);

  /**
   * One scene: reads the parameters, owns the mesh and the physics modules,
   * and runs the time loop. Parsing and checking happen in the constructor,
   * so that bad input fails before any output is written.
   */
  template <int dim>
  class Simulator
  {
  public:
    explicit Simulator(ParameterHandler &prm);
    ~Simulator();
    /// Runs all steps; returns the process exit code (0 = success).
    int run();

  private:
    void write_fields(unsigned int step) const;
    void write_summary(const std::string &status) const;
    double validation_value() const;
    double pressure_roughness() const;
    void   log(const std::string &line) const;

    ParameterHandler                     &prm;
    RunParameters                         run_parameters;
    GeometryParameters                    geometry;
    MechanicalBoundaryConditions<dim>     bc;
    SolverParameters                      solver_parameters;
    ValidationParameters                  validation;
    std::unique_ptr<ConstitutiveModel>    model;
    Triangulation<dim>                    tria;
    std::unique_ptr<MixedMechanics<dim>>  mechanics;

    /// Per-vertex total displacement (the particles' displacement field).
    std::vector<Tensor<1, dim>> displacement;

    double       time = 0;
    unsigned int steps_done = 0, newton_total = 0, cut_backs = 0;
    double       wall_seconds = 0;
    mutable std::ofstream log_file, statistics_file;
    mutable std::vector<std::pair<double, std::string>> pvd_records;
  };

  /// Creates and runs the scene in `prm` with the Dimension it names.
  int run_scene(ParameterHandler &prm);
} // namespace pfem_cut
