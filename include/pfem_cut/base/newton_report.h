#pragma once

#include <array>
#include <limits>
#include <string>
#include <vector>

namespace pfem_cut
{
  /// One iterate of a Newton solve (Output/Write Newton trace): assembled,
  /// or found to invert a cell before any assembly.
  struct NewtonIterate
  {
    /// What the solver did with the iterate.
    enum class Outcome
    {
      accepted,    ///< a Newton iterate: converged, or the next correction starts from it
      halved,      ///< rejected by the line search: the correction is halved
      inverted,    ///< the correction inverts a cell (not assembled): halved
      reassembled, ///< predicted converged but not: assembled again with the tangent
      reset,       ///< the extrapolated guess inverts a cell (not assembled), or fails in the assembly: restarted from Δu = 0
      failed       ///< the assembly failed (an inverted cell, a non-finite residual), or the linear solve
    };
    unsigned int iteration = 0; ///< Newton corrections applied before this iterate
    Outcome      outcome = Outcome::accepted;
    /// The relative residual and its displacement and pressure parts
    /// (doc/theory.md, "Newton"); NaN where the assembly failed or none was
    /// made (inverted, and reset at an inverted cell).
    double residual = 0, residual_u = 0, residual_p = 0;
    double step_length = 1; ///< fraction of the correction applied
    /// The vertex with the largest displacement residual: that residual
    /// over the force scale, its trial position, whether on the boundary.
    /// Where no assembly was made (inverted, and reset at an inverted cell):
    /// NaN, and the trial centre of the first inverted cell, whether it has
    /// a boundary vertex.
    double                largest_node_residual = 0;
    std::array<double, 3> largest_node_position{};
    bool                  largest_node_on_boundary = false;
    /// Its signed distance to the rigid tool at the end of the step (NaN
    /// without a tool; filled in by the Simulator, which knows the tool).
    double largest_node_tool_distance = std::numeric_limits<double>::quiet_NaN();
  };

  /// Outcome of one Newton solve.
  struct NewtonReport
  {
    bool                converged = false;
    unsigned int        iterations = 0;
    unsigned int        line_search_cuts = 0; ///< halvings of Newton steps
    /// Residual-only assemblies at an iterate predicted converged that was
    /// not (that iterate was then assembled again with the tangent).
    unsigned int        extra_assemblies = 0;
    /// Starts again from Δu = 0 after the extrapolated guess inverted a cell.
    unsigned int        predictor_resets = 0;
    std::vector<double> residuals; ///< relative residual per iteration
    std::string         failure;   ///< why it failed, with where
    /// On failure: the vertex with the largest displacement residual, its
    /// trial position x_n + Δu, and whether it lies on the boundary.
    int                 worst_vertex = -1;
    std::array<double, 3> worst_position{};
    bool                worst_on_boundary = false;
    /// Every assembled iterate, if MixedMechanics::record_iterations is on.
    std::vector<NewtonIterate> trace;
  };
} // namespace pfem_cut
