#pragma once

#include <deal.II/base/parameter_handler.h>

#include <string>
#include <vector>

namespace pfem_cut
{
  using namespace dealii;

  /// Global settings: dimension, time stepping, output ("top level",
  /// "subsection Time", "subsection Output").
  struct RunParameters
  {
    unsigned int dimension = 2;
    std::string  output_directory = "output";
    double       time_step = 1.33e-6;
    unsigned int n_steps   = 500;
    /// Adaptive stepping: a failed step is retried with Δt/2 down to this.
    double       min_time_step = 0;
    /// Δt doubles back (up to the nominal Δt) after a step with at most
    /// this many Newton iterations.
    unsigned int easy_iterations = 4;
    /// After this many halvings of a remeshed step's Δt, the step is retried
    /// once on the mesh before its remesh (0 = never).
    unsigned int retry_without_remesh_after = 4;
    unsigned int output_interval = 10; ///< VTU every N steps (0 = none)
    bool         write_vtu = true;
    bool         write_hdf5 = false; ///< HDF5 + XDMF fields, forces.h5
    bool         write_csv = false; ///< plain-text snapshots for the plot scripts
    bool         write_newton_trace = false; ///< newton_trace.csv, a row per Newton iterate
    double       thickness = 1e-3; ///< 2D out-of-plane thickness [m] for forces
    double       temperature = 293.15; ///< uniform temperature when isothermal [K]
    bool         quiet = false;
    unsigned int checkpoint_interval = 0; ///< checkpoint every N steps (0 = on a stop signal only)
    bool         rigid_tool = false; ///< a rigid tool with penalty contact ("Tool", "Contact")

    static void declare_parameters(ParameterHandler &prm);
    void        parse_parameters(ParameterHandler &prm);
  };

  /// What summary.json compares with a reference for a validation scene.
  struct ValidationParameters
  {
    std::string         quantity = "none";
    std::vector<double> point;
    unsigned int        component = 0;
    unsigned int        boundary_id = 0;
    double              scale = 1.0;
    double              reference = 0.0;
    bool                has_reference = false;

    static void declare_parameters(ParameterHandler &prm);
    void        parse_parameters(ParameterHandler &prm);
  };
} // namespace pfem_cut
