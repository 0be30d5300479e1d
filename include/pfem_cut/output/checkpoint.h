#pragma once

#include <pfem_cut/constitutive/material_state.h>
#include <pfem_cut/geometry/simplex_mesh.h>
#include <pfem_cut/output/summary_writer.h>
#include <pfem_cut/pfem/particle_cloud.h>
#include <pfem_cut/pfem/pfem_step.h>

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace pfem_cut
{
  /**
   * Everything a run needs to continue from the start of step `step + 1`,
   * the point where the PFEM remesh is about to rebuild the mesh from the
   * particles (Section 3, point 1): there the state is the converged
   * configuration x_n with its material points and nodal fields, and nothing
   * else survives the remesh. The counters and the output bookkeeping make
   * the continued run's files the same as those of an uninterrupted one.
   */
  template <int dim>
  struct CheckpointState
  {
    /// The run's parameters as a complete .prm text (parameters.prm).
    std::string parameters;

    // The time loop.
    unsigned int step = 0; ///< accepted steps
    double       time = 0, last_dt = 0;
    double       next_dt = 0; ///< TimeStepControl::current()
    RunTotals    totals;      ///< with cut_backs and the wall time so far

    // The configuration x_n: the mesh with its cells in active-cell order,
    // the material points (MixedMechanics::states()), the particles' nodal
    // fields by name and boundary tags (positions = mesh.vertices).
    SimplexMesh<dim>           mesh;
    std::vector<MaterialState> states;
    /// MixedMechanics::yield_memos() (reset by a remesh, kept in between).
    std::vector<StaticYieldMemo> yield_memos;
    ParticleCloud<dim>         particles;
    unsigned int               bodies = 1;
    PfemStatistics             pfem_statistics;
    /// Δt of the last converged step: the scale of the extrapolated initial
    /// guess of the next Newton step.
    double previous_dt = 0;

    // The modules' counters that summary.json reports.
    std::array<unsigned int, 2> layout_predictions{}; ///< used, failed
    std::array<double, 3>       mechanics_seconds{};  ///< assembly, solve, contact
    std::array<unsigned int, 2> heat_solves{};        ///< iterative, direct
    /// LuReuseSolver::Statistics: factorizations, reused solves, GMRES
    /// iterations, rejected reuses.
    std::array<unsigned int, 4> linear_solves{};

    // The output so far.
    std::vector<std::array<double, 3>> force_history; ///< ForceHistory rows
    double                             max_penetration = 0;
    /// Bytes of forces.csv, statistics.csv and newton_trace.csv (0: not
    /// written) up to this step.
    std::uintmax_t forces_bytes = 0, statistics_bytes = 0, newton_trace_bytes = 0;
    /// The snapshot series (FieldWriter::series()).
    std::string snapshot_series;
  };

  /**
   * Writes `state` as `directory`/checkpoint-NNNNN.h5 (NNNNN = its step),
   * atomically: into checkpoint-NNNNN.h5.tmp, fsync, rename. Then removes
   * every checkpoint but the two newest. Returns the file written.
   *
   * The file is plain HDF5 with global arrays (doc/user_guide.md,
   * "Checkpoint and restart"), independent of the number of ranks.
   */
  template <int dim>
  std::filesystem::path write_checkpoint(const CheckpointState<dim> &state, const std::filesystem::path &directory);

  /// Reads a file of write_checkpoint(); throws if it is not one or was
  /// written for another dimension.
  template <int dim>
  CheckpointState<dim> read_checkpoint(const std::filesystem::path &file);

  /// The dimension and the parameter text stored in a checkpoint.
  struct CheckpointHeader
  {
    unsigned int dimension = 0, step = 0;
    std::string  parameters;
  };
  CheckpointHeader read_checkpoint_header(const std::filesystem::path &file);

  /// The checkpoints in `directory`, newest (highest step) first.
  std::vector<std::filesystem::path> checkpoints_in(const std::filesystem::path &directory);

  /// Removes the checkpoints (and unfinished .tmp files) of an earlier run
  /// in `directory`; returns the number removed.
  unsigned int remove_checkpoints(const std::filesystem::path &directory);

  /// Removes the snapshot files (fields-, cells-, nodes-, tool-NNNNN.*) with
  /// NNNNN > `step`: what a run that continues from step `step` writes anew.
  unsigned int remove_snapshots_after(const std::filesystem::path &directory, unsigned int step);

  /**
   * Builds `tria` from `mesh` with the cells in the given order (the mesh of
   * simplex_mesh_of(), in active-cell order), so that vertex, cell and DoF
   * numbering are those of the triangulation the mesh was taken from.
   * Throws if deal.II does not keep the order.
   */
  template <int dim>
  void rebuild_triangulation(const SimplexMesh<dim> &mesh, Triangulation<dim> &tria);
} // namespace pfem_cut
