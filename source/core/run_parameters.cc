#include <pfem_cut/base/input_error.h>
#include <pfem_cut/core/run_parameters.h>
#include <pfem_cut/core/shared_libraries.h>
#include <pfem_cut/base/string_lists.h>

namespace pfem_cut
{
  void
  RunParameters::declare_parameters(ParameterHandler &prm)
  {
    prm.declare_entry("Dimension", "2", Patterns::Integer(2, 3),
                      "Space dimension: 2 (plane strain) or 3.");
    declare_shared_libraries_parameter(prm);
    prm.enter_subsection("Time");
    prm.declare_entry("Time step", "1.33e-6", Patterns::Double(0), "Δt [s].");
    prm.declare_entry("Number of steps", "500", Patterns::Integer(0),
                      "Nominal steps: the run ends at time (Number of steps)·(Time step).");
    prm.declare_entry("Minimum time step", "1e-3", Patterns::Double(0),
                      "A step that fails (Newton diverges or stalls, an element inverts, remeshing "
                      "fails) is retried with Δt/2, down to this fraction of 'Time step'; below it "
                      "the run stops with an error.");
    prm.declare_entry("Easy step iterations", "4", Patterns::Integer(1),
                      "After a cut-back, Δt doubles again (up to 'Time step') after every step that "
                      "converged in at most this many Newton iterations.");
    prm.declare_entry("Retry without remesh after", "4", Patterns::Integer(0),
                      "A remeshed step whose Newton solve still fails after this many halvings of Δt is "
                      "retried once on the mesh before its remesh (the previous step's converged state) at "
                      "its first Δt, then halved again if need be; the next step remeshes as usual. A remesh "
                      "can leave a configuration that no Δt resolves (a particle inside the tool that the "
                      "α-shape made interior gets no contact force). 0 = never.");
    prm.leave_subsection();
    prm.enter_subsection("Output");
    prm.declare_entry("Output directory", "output", Patterns::Anything(),
                      "Folder for parameters.prm, log.txt, statistics.csv, summary.json and fields.");
    prm.declare_entry("Output interval", "10", Patterns::Integer(0),
                      "Write VTU fields every N steps (and the last step); 0 = never.");
    prm.declare_entry("Write VTU", "true", Patterns::Bool(),
                      "Write fields-NNNNN.vtu and fields.pvd for ParaView at each output step.");
    prm.declare_entry("Write HDF5", "false", Patterns::Bool(),
                      "Also write fields-NNNNN.h5 with fields.xdmf (ParaView opens the series) and, with a "
                      "tool, forces.h5 with the force history.");
    prm.declare_entry("Write CSV snapshots", "false", Patterns::Bool(),
                      "Also write nodes-NNNNN.csv and cells-NNNNN.csv (plain text) at each output step, "
                      "read by contrib/plot_field.py.");
    prm.declare_entry("Write Newton trace", "false", Patterns::Bool(),
                      "Write newton_trace.csv: a row per Newton iterate of every attempt of every step "
                      "(failed attempts included), with the relative residual and its displacement and "
                      "pressure parts, the line-search step length, and where the largest nodal residual "
                      "sits (or, for an iterate halved because it inverts a cell, where that cell is). For "
                      "finding where a slow or failed step spends its iterations.");
    prm.declare_entry("Quiet", "false", Patterns::Bool(), "Print no progress line to the terminal.");
    prm.declare_entry("Checkpoint interval", "0", Patterns::Integer(0),
                      "Write checkpoint-NNNNN.h5 (the state that `pfem_cut --resume` continues from) every "
                      "N steps, at the next step that remeshes; the last two are kept. 0 = only when "
                      "stopped by SIGINT/SIGTERM.");
    prm.leave_subsection();
    prm.enter_subsection("Physics");
    prm.declare_entry("Thickness", "1e-3", Patterns::Double(0),
                      "Out-of-plane thickness [m] of a 2D (plane-strain) scene; forces are for it.");
    prm.declare_entry("Temperature", "293.15", Patterns::Double(0),
                      "Uniform temperature [K] of an isothermal scene.");
    prm.declare_entry("Rigid tool", "false", Patterns::Bool(),
                      "A rigid cutting tool (subsection Tool) in penalty contact (subsection Contact) "
                      "with the workpiece boundary; writes forces.csv.");
    prm.leave_subsection();
  }

  void
  RunParameters::parse_parameters(ParameterHandler &prm)
  {
    dimension = prm.get_integer("Dimension");
    prm.enter_subsection("Time");
    time_step = prm.get_double("Time step");
    n_steps   = prm.get_integer("Number of steps");
    min_time_step   = prm.get_double("Minimum time step");
    easy_iterations = prm.get_integer("Easy step iterations");
    retry_without_remesh_after = prm.get_integer("Retry without remesh after");
    prm.leave_subsection();
    prm.enter_subsection("Output");
    output_directory = prm.get("Output directory");
    output_interval  = prm.get_integer("Output interval");
    quiet            = prm.get_bool("Quiet");
    checkpoint_interval = prm.get_integer("Checkpoint interval");
    write_vtu        = prm.get_bool("Write VTU");
    write_csv        = prm.get_bool("Write CSV snapshots");
    write_hdf5       = prm.get_bool("Write HDF5");
    write_newton_trace = prm.get_bool("Write Newton trace");
    prm.leave_subsection();
    prm.enter_subsection("Physics");
    thickness   = prm.get_double("Thickness");
    temperature = prm.get_double("Temperature");
    rigid_tool  = prm.get_bool("Rigid tool");
    prm.leave_subsection();
    require_input(time_step > 0, "Time/Time step", "must be > 0");
    require_input(min_time_step > 0 && min_time_step <= 1, "Time/Minimum time step", "must lie in (0, 1]");
    require_input(thickness > 0, "Physics/Thickness", "must be > 0");
    require_input(!output_directory.empty(), "Output/Output directory", "must not be empty");
  }

  void
  ValidationParameters::declare_parameters(ParameterHandler &prm)
  {
    prm.enter_subsection("Validation");
    prm.declare_entry("Quantity", "none", Patterns::Selection("none|point displacement|reaction"),
                      "What summary.json reports as `value`: the total displacement component at "
                      "the vertex nearest to 'Point', or a reaction force component on 'Boundary id', "
                      "each times 'Scale'.");
    prm.declare_entry("Point", "", Patterns::Anything(), "Point [m] for 'point displacement'.");
    prm.declare_entry("Component", "0", Patterns::Integer(0, 2), "Vector component.");
    prm.declare_entry("Boundary id", "0", Patterns::Integer(0, 254), "Boundary id for 'reaction'.");
    prm.declare_entry("Scale", "1", Patterns::Double(), "Factor applied to the quantity.");
    prm.declare_entry("Reference value", "", Patterns::Anything(),
                      "Reference (analytical or finest-mesh) value; empty = none.");
    prm.leave_subsection();
  }

  void
  ValidationParameters::parse_parameters(ParameterHandler &prm)
  {
    prm.enter_subsection("Validation");
    quantity    = prm.get("Quantity");
    point       = parse_doubles(prm.get("Point"), "Validation/Point");
    component   = prm.get_integer("Component");
    boundary_id = prm.get_integer("Boundary id");
    scale       = prm.get_double("Scale");
    const auto r = parse_doubles(prm.get("Reference value"), "Validation/Reference value");
    has_reference = !r.empty();
    reference     = has_reference ? r[0] : 0.0;
    prm.leave_subsection();
  }
} // namespace pfem_cut
